#pragma once
// The chordwise-flexible run (seed 001 eq. A3 on the quasi-steady model; docs/BEAM.md): one
// Euler-Bernoulli chord per wing at r2 sets a passive pitch that the blade-element model sees,
// run cycle by cycle until the passive pitch is periodic.
#include "study/run.hpp"

namespace wb {

// Summary: the standard cycle means of the periodic cycle (forces with the passive pitch)
// plus chordwise_* keys (scales Pi0, Pi1, k, f/f1; passive pitch amplitude and mean; trailing
// edge deflection; cycles to periodic); time series: the periodic cycle with eta_deg the
// effective feathering (rigid program + passive pitch), eta_rigid_deg, passive_pitch_deg and
// te_deflection_over_chord.
RunResult run_chordwise(const RunConfig &cfg, const RunControl &control = {});

} // namespace wb
