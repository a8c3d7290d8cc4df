#pragma once
// The spanwise bending run (seed 002; structure/bending_analysis.hpp, docs/BENDING.md): the
// rigid quasi-steady run of the spec (its forces, powers and, with induced velocity on, the
// converged downwash), then the bending analysis of the right wing over one cycle in the same
// air.
#include "study/run.hpp"

namespace wb {

// Summary: the rigid run's keys plus bending_* keys (one wing); time series: the standard
// columns plus bending_* columns; tables["spanwise_profiles"]: one row per (time bin, blade).
RunResult run_spanwise_bending(const RunConfig &cfg, const RunControl &control = {});

} // namespace wb
