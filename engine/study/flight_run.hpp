#pragma once
// Flight-dynamics runs of a spec (docs/FLIGHT.md): free flight from a trimmed state, trim,
// stability derivatives and modes (engine/flight), and the closed-loop pitch control of
// seed 003 (flight/pitch_control). run_spec (study/run.hpp) dispatches here when the spec has
// a "flight" or "control" member.
#include "flight/cycle_average.hpp"
#include "study/run.hpp"

namespace wb {

// The averaged model's view of a run spec: morphology, prescribed kinematics, mass properties
// (body inertias from the spec's flight section, or body_inertia_from_pitch).
FlightSetup flight_setup(const RunConfig &cfg);

// /flight runs: trim, stability (derivatives, A and B, modes, pole loci) or free flight
RunResult run_flight(const RunConfig &cfg, const RunControl &control = {});
// /control runs (seed 003): linear analysis and stability map, delay map, delayed response,
// fit of the gains to a trajectory, passive coefficients measured on the aerodynamic model
RunResult run_control(const RunConfig &cfg, const RunControl &control = {});

} // namespace wb
