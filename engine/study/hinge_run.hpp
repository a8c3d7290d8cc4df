#pragma once
// Runs with a passive feathering hinge (seed 000): the hinge-FSI run to periodicity, and the
// impulse-disturbance run that follows it (docs/HINGE.md).
#include "study/run.hpp"

namespace wb {

// The hinge motion from the rigid program until periodic (cfg.hinge), then, when
// cfg.disturbance is on, the disturbed cycles. Summary: the standard cycle means of the
// periodic cycle plus the hinge_* keys (and disturbance_* keys); time series: the periodic
// cycle, or the disturbed cycles when disturbed.
RunResult run_feathering_hinge(const RunConfig &cfg, const RunControl &control = {});

// Seed 000 eq. 16: C_z,e(t_k) = 1 / (T Fz_ref) * integral_{t-T/2}^{t+T/2} F_z,e dt, a centred
// moving mean over one period of the uniformly sampled F_z (steps samples per period),
// normalised by the undisturbed mean Fz_ref. Samples before the first one are taken from the
// periodic reference cycle `before` (the motion is periodic there); rows whose window runs
// past the last sample are NaN.
std::vector<Real> normalised_vertical_force(const std::vector<Real> &fz_N,
                                            const std::vector<Real> &before, int steps,
                                            Real fz_ref_N);

} // namespace wb
