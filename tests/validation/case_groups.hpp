#pragma once
// Groups of validation cases, one file each (tests/validation/*_cases.cpp), collected by
// run_all() in cases.cpp.
#include "validation/cases.hpp"

namespace wb::validation {

void hinge_cases(std::vector<Case> &out);   // seed 000 feathering hinge (hinge_cases.cpp)
void bending_cases(std::vector<Case> &out); // seed 002 spanwise bending (bending_cases.cpp)
void beam_cases(std::vector<Case> &out);    // chordwise beam, seed 001 eq. A3 (beam_cases.cpp)
void control_cases(std::vector<Case> &out); // seed 003 closed-loop pitch control
void flight_cases(std::vector<Case> &out);  // trim, derivatives, modes (flight_cases.cpp)
void cfd_cases(std::vector<Case> &out);     // Navier-Stokes solver, Taylor-Green (cfd_cases.cpp)

} // namespace wb::validation
