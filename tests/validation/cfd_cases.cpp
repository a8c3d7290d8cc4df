// Validation of the Navier-Stokes solver (engine/cfd, docs/CFD.md) on the analytic 2D
// Taylor-Green vortex (VALIDATION.md "CFD"): observed order of accuracy under refinement and
// the kinetic-energy decay. The cylinder at Re = 100 takes minutes per grid; its convergence
// table is a recorded run (tests/validation/recorded/cfd_cylinder.md, appended to the report).
#include "validation/case_groups.hpp"

#include "cfd/navier_stokes.hpp"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace wb::validation {

namespace {

struct TaylorGreenRun {
  double l2 = 0;           // relative L2 error of the velocity at t
  double energy_ratio = 0; // E(t) / E(0)
};

// u = sin x cos y e^{-2 nu t}, v = -cos x sin y e^{-2 nu t} on [0, 2 pi]^2, n^2 cells, to t = 1
TaylorGreenRun taylor_green(int n, double nu) {
  cfd::FlowConfig<2> c;
  c.cells = {n, n};
  c.h_m = 2 * kPi / n;
  c.viscosity_m2_s = nu;
  cfd::FlowSolver<2> s(c);
  s.set_velocity([](const cfd::VecD<2> &x) {
    return cfd::VecD<2>(std::sin(x[0]) * std::cos(x[1]), -std::cos(x[0]) * std::sin(x[1]));
  });
  const double e0 = s.diagnostics().kinetic_energy_J, T = 1;
  while (s.time() < T - 1e-12)
    s.step(std::min(s.suggest_dt(), T - s.time()));
  const double F = std::exp(-2 * nu * s.time());
  double e2 = 0, r2 = 0;
  const auto &g = s.grid();
  for (int a = 0; a < 2; ++a)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const auto x = g.face({i, j}, a);
        const double exact =
            a == 0 ? F * std::sin(x[0]) * std::cos(x[1]) : -F * std::cos(x[0]) * std::sin(x[1]);
        const double v = s.velocity(a)[static_cast<std::size_t>(g.index({i, j}))];
        e2 += (v - exact) * (v - exact);
        r2 += exact * exact;
      }
  return {std::sqrt(e2 / r2), s.diagnostics().kinetic_energy_J / e0};
}

} // namespace

void cfd_cases(std::vector<Case> &out) {
  const double nu = 0.1;
  const TaylorGreenRun r16 = taylor_green(16, nu), r32 = taylor_green(32, nu),
                       r64 = taylor_green(64, nu);
  char note[320];
  std::snprintf(note, sizeof note,
                "relative L2 velocity error at t = 1, nu = 0.1: %.3e (16^2), %.3e (32^2), "
                "%.3e (64^2); the MAC central differences are second order, RK3 third",
                r16.l2, r32.l2, r64.l2);
  out.push_back({"cfd-tg-order-32-64",
                 "2D Taylor-Green vortex: observed order of accuracy, 32^2 -> 64^2",
                 "analytic (VALIDATION.md CFD; second-order scheme)", "-", 2.0,
                 std::log2(r32.l2 / r64.l2), 0.05, Expect::kPass, note});
  out.push_back({"cfd-tg-order-16-32",
                 "2D Taylor-Green vortex: observed order of accuracy, 16^2 -> 32^2",
                 "analytic (VALIDATION.md CFD; second-order scheme)", "-", 2.0,
                 std::log2(r16.l2 / r32.l2), 0.05, Expect::kPass,
                 "the same runs; the ratio 4 per halving of h holds from the coarsest grid"});
  out.push_back(
      {"cfd-tg-energy-64", "2D Taylor-Green vortex: kinetic energy E(1) / E(0) at 64^2, nu = 0.1",
       "analytic e^{-4 nu t} (VALIDATION.md CFD)", "-", std::exp(-4 * nu), r64.energy_ratio, 1e-3,
       Expect::kPass, "0.1 %: the error is the velocity's (1.6e-4), doubled"});
}

} // namespace wb::validation
