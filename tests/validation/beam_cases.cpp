// Validation of the chordwise Euler-Bernoulli beam (engine/structure/chordwise_beam.hpp,
// seed 001 eq. A3): closed-form beam theory and seed 001's fruit-fly section (docs/BEAM.md).
#include "validation/case_groups.hpp"

#include "structure/chordwise_beam.hpp"

#include <cmath>
#include <vector>

namespace wb::validation {

namespace {

// seed 001 §2.3: f = 218 Hz, c = 0.8 mm, h_s / c = 1.5e-3, rho_w = 1000 kg/m^3, r2 = 1.31 mm,
// R = 2.39 mm; Table 1 row 3: E = 0.6 GPa, Z = 72 deg, k = 0.244, f / f1 = 0.414
constexpr double kF = 218, kC = 0.8e-3, kHs = 1.5e-3, kRhoW = 1000, kR2 = 1.31e-3, kR = 2.39e-3;
constexpr double kE = 6e8, kZ = 72 * kPi / 180;

ChordwiseBeam seed001_beam(int elements) {
  const double U = 2 * kPi * kF * kR2 * kZ; // seed 001: U = 2 pi f r2 Z
  BeamParams p;
  p.elements = elements;
  p.pi0 = beam_pi0(kRhoW / kAirDensity_kg_m3, kHs, reduced_frequency(kF, kC, U));
  p.pi1 = beam_pi1(kE, kHs, kAirDensity_kg_m3, U);
  return ChordwiseBeam(p);
}

} // namespace

void beam_cases(std::vector<Case> &out) {
  {
    // first chordwise natural frequency of the seed's wing strip, FE (8 elements) in the
    // non-dimensional form of eq. A3 vs the cantilever formula in Hz
    const double w1 = seed001_beam(8).natural_frequencies(1)[0]; // rad per unit tau
    out.push_back({"001-beam-f1",
                   "first chordwise natural frequency, clamped-free strip, "
                   "c = 0.8 mm, h_s = 1.2 um, E = 0.6 GPa, 8 Hermite elements",
                   "Euler-Bernoulli cantilever (k1 L)^2 / (2 pi c^2) sqrt(E h_s^2 / 12 rho_w), "
                   "k1 L = 1.8751 (seed 001 §2.3 rounds it to 1.875)",
                   "Hz", cantilever_first_frequency_hz(kE, kHs * kC, kRhoW, kC),
                   w1 / (2 * kPi) * kF, 1e-4, Expect::kPass,
                   "0.01 %: the consistent-mass FE converges as N^-4 from above (2e-6 at N = 8)"});
  }
  {
    // static tip deflection under a uniform load, the seed's non-dimensional beam
    const ChordwiseBeam b = seed001_beam(10);
    const double q = 1.0; // F* = p / (rho U^2)
    const std::vector<double> load(static_cast<std::size_t>(b.node_count()), q);
    out.push_back({"beam-static-uniform",
                   "tip deflection v*/c of a clamped chord under a uniform "
                   "load F* = 1, seed 001 fruit-fly Pi1, 10 elements",
                   "q L^4 / (8 EI) with EI = Pi1, L* = 1", "-", q / (8 * b.params().pi1),
                   b.static_deflection(load).deflection.back(), 1e-9, Expect::kPass,
                   "Hermite cubic elements are nodally exact for polynomial loads"});
  }
  {
    const ChordwiseBeam b = seed001_beam(16);
    const double ratio = 2 * kPi / b.natural_frequencies(1)[0]; // f / f1
    out.push_back(
        {"001-table1-f-over-f1",
         "frequency ratio f / f1 of the fruit-fly wing strip at E = 0.6 GPa (beam model)",
         "seed 001 Table 1 (E = 0.6 GPa)", "-", 0.414, ratio, 0.02, Expect::kKnownDeviation,
         "eq. 2.2 with the c^2 its units need, c = 0.8 mm, h_s/c = 1.5e-3, rho_w = 1000 kg/m^3 "
         "and the beam of eq. A3 all give f/f1 = 0.929; every row of Table 1 equals that value "
         "times k R / r2 (0.445 here) to 0.3 %, so the table uses a normalisation the text does "
         "not state; the beam follows the equations"});
  }
}

} // namespace wb::validation
