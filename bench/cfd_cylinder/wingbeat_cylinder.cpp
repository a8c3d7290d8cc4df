// The wingbeat half of the Re = 100 cylinder benchmark (bench/cfd_cylinder/compare.sh): the
// engine/cfd solver on a uniform grid with a sponge, the same start-up kick as the OpenFOAM
// case by default (the cylinder spins at kick_omega rad/s until t = 2, ramping to rest by t = 3;
// --kick-from, --kick-time, --kick-ramp move it), and the
// force history as CSV with the header t,wall_s,cd,cl (analyse_forces.py reads it).
//
// usage: wb_cfd_cylinder OUT.csv [--ppd N] [--x0 X] [--x1 X] [--half-height Y] [--sponge W]
//                        [--sponge-time ETA_SP] [--cfl C] [--threads T] [--end T] [--kick-omega W]
//                        [--re 100]
//                        [--mask-width 1] [--mask-offset 0.4] [--incremental-pressure 1|0]
//                        [--vorticity-sponge 0|1]
//                        [--kick-from 0] [--kick-time 2]
//                        [--kick-ramp 1] [--profile U.csv] [--profile-window 30]
// --sponge-time sets the sponge's relaxation time eta_sp [s] (0: the solver's default 0.1 w / U);
// --vorticity-sponge 1 (the default here) makes the sponge damp the vorticity instead of
// relaxing the velocity (FlowConfig::vorticity_sponge, docs/CFD.md "Vorticity sponge"); 0 is
// the velocity sponge of the records before 2026-12-22;
// --profile writes the time-mean u over the last --profile-window time units along x, on the
// centre line and averaged across the rows outside the lateral sponge (x,u_centreline,
// u_mean_outside_sponge): how much of the wake comes back through the periodic inflow. It samples
// every 10th step (a per-step mean, not a per-time one) and its cost counts in wall_s.
// D = 1 m, U = 1 m/s, nu = 1 / Re m^2/s; lengths in D, times in D/U. The default box puts the
// sponge's inner edges 30 D upstream, 18 D downstream and 14 D to the sides, with eta_sp 0.05
// s, and the vorticity sponge. With the velocity sponge and the plain projection, 10 D upstream
// and the solver's default eta_sp (0.2 s here; --vorticity-sponge 0 --incremental-pressure 0
// --x0 -12 --sponge-time 0.2, the defaults before)
// the wake's remnant comes back through the periodic inflow, and St, C_D and C_L' move by 3.4,
// 4.9 and 27 % over eta_sp 0.4-0.025 (tests/validation/recorded/cfd_cylinder.md "The far
// field").
#include "cfd/navier_stokes.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

int main(int argc, char **argv) {
  using namespace wb;
  using namespace wb::cfd;
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0) {
    std::fprintf(stderr,
                 "usage: %s OUT.csv [--ppd 24] [--x0 -32] [--x1 20] [--half-height 16] "
                 "[--sponge 2] [--sponge-time 0.05] [--cfl 0.5] [--threads 1] [--end 80] "
                 "[--kick-omega 1] [--re 100] "
                 "[--mask-width 1] [--mask-offset 0.4] [--incremental-pressure 1] "
                 "[--vorticity-sponge 1] "
                 "[--profile U.csv] [--profile-window 30]\n",
                 argv[0]);
    return 2;
  }
  double ppd = 24, x0 = -32, x1 = 20, ym = 16, sponge = 2, cfl = 0.5, end = 80, kick = 1, re = 100;
  double sponge_time = 0.05;  // eta_sp [s]; 0: the solver's default 0.1 w / U
  std::string profile;        // CSV of the time-mean u along x; empty: none
  double profile_window = 30; // the last time units it averages over
  double mask_width = 1, mask_offset = FlowConfig<2>{}.mask_offset, kick_from = 0, kick_time = 2,
         kick_ramp = 1;
  bool incremental = FlowConfig<2>{}.incremental_pressure; // the solver's default
  // the vorticity sponge by default (not the solver's default): its answer does not wander
  // with eta_sp and the box as the velocity sponge's does (cfd_cylinder.md "The vorticity
  // sponge")
  bool vorticity_sponge = true;
  int threads = 1;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    const double v = std::atof(argv[i + 1]);
    if (k == "--ppd")
      ppd = v;
    else if (k == "--x0")
      x0 = v;
    else if (k == "--x1")
      x1 = v;
    else if (k == "--half-height")
      ym = v;
    else if (k == "--sponge")
      sponge = v;
    else if (k == "--profile")
      profile = argv[i + 1];
    else if (k == "--profile-window")
      profile_window = v;
    else if (k == "--sponge-time")
      sponge_time = v;
    else if (k == "--cfl")
      cfl = v;
    else if (k == "--threads")
      threads = static_cast<int>(v);
    else if (k == "--end")
      end = v;
    else if (k == "--kick-omega")
      kick = v;
    else if (k == "--kick-from")
      kick_from = v;
    else if (k == "--kick-time")
      kick_time = v;
    else if (k == "--kick-ramp")
      kick_ramp = v;
    else if (k == "--re")
      re = v;
    else if (k == "--mask-width")
      mask_width = v;
    else if (k == "--mask-offset")
      mask_offset = v;
    else if (k == "--incremental-pressure")
      incremental = v != 0;
    else if (k == "--vorticity-sponge")
      vorticity_sponge = v != 0;
    else {
      std::fprintf(stderr, "unknown option %s\n", k.c_str());
      return 2;
    }
  }
  FlowConfig<2> c;
  c.incremental_pressure = incremental;
  c.h_m = 1.0 / ppd;
  c.cells = {static_cast<int>(std::lround((x1 - x0) * ppd)),
             static_cast<int>(std::lround(2 * ym * ppd))};
  c.origin_m = VecD<2>(x0, -ym);
  c.viscosity_m2_s = 1 / re;
  c.mask_half_width_cells = mask_width;
  c.mask_offset = mask_offset;
  c.far_field = [](Real) { return VecD<2>(1, 0); };
  c.sponge_width_m = sponge;
  c.sponge_time_s = sponge_time;
  c.vorticity_sponge = vorticity_sponge;
  c.reference_speed_m_s = 1;
  c.cfl = cfl;
  c.threads = threads;
  const auto t_start = std::chrono::steady_clock::now();
  FlowSolver<2> s(c);
  Shape2 circle;
  circle.a = 0.5;
  // spin at kick rad/s over [kick_from, kick_time], then ramp linearly to rest over kick_ramp
  RigidBody2 body(circle, [=](Real t) {
    Pose2 p;
    if (t >= kick_from && t < kick_time)
      p.rate_rad_s = kick;
    else if (t >= kick_time && t < kick_time + kick_ramp)
      p.rate_rad_s = kick * (1 - (t - kick_time) / kick_ramp);
    return p;
  });
  s.add_body(&body, true);
  std::FILE *f = std::fopen(argv[1], "w");
  if (!f) {
    std::fprintf(stderr, "cannot write %s\n", argv[1]);
    return 1;
  }
  std::fprintf(f, "t,wall_s,cd,cl\n");
  long steps = 0;
  // time-mean u over the last profile_window time units, sampled every 10th step
  std::vector<double> u_sum, u_now;
  double samples = 0;
  while (s.time() < end) {
    if (!profile.empty() && s.time() > end - profile_window && steps % 10 == 0) {
      s.centred_velocity(0, u_now);
      u_sum.resize(u_now.size(), 0.0);
      for (std::size_t q = 0; q < u_now.size(); ++q)
        u_sum[q] += u_now[q];
      ++samples;
    }
    if (s.step(s.suggest_dt()) != StepStatus::kOk) {
      std::fprintf(stderr, "the flow diverged at t = %g\n", s.time());
      return 1;
    }
    ++steps;
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    // C = F / (1/2 rho U^2 D), rho = U = D = 1
    std::fprintf(f, "%.6f,%.4f,%.6f,%.6f\n", s.time(), wall, 2 * s.loads(0).force[0],
                 2 * s.loads(0).force[1]);
  }
  std::fclose(f);
  if (!profile.empty() && samples > 0 && ym > sponge) {
    // per grid column: the time-mean u on the centre line (the row above y = 0) and averaged
    // over the rows outside the lateral sponge layers
    std::FILE *pf = std::fopen(profile.c_str(), "w");
    if (!pf) {
      std::fprintf(stderr, "cannot write %s\n", profile.c_str());
      return 1;
    }
    const auto n0 = static_cast<std::size_t>(s.grid().n(0));
    const auto n1 = static_cast<std::size_t>(s.grid().n(1));
    const std::size_t centre = n1 / 2;
    std::fprintf(pf, "x,u_centreline,u_mean_outside_sponge\n");
    for (std::size_t i = 0; i < n0; ++i) {
      double sum = 0, rows = 0;
      for (std::size_t j = 0; j < n1; ++j) {
        const double y = -ym + (static_cast<double>(j) + 0.5) / ppd;
        if (std::abs(y) < ym - sponge) {
          sum += u_sum[j * n0 + i];
          ++rows;
        }
      }
      std::fprintf(pf, "%.4f,%.6f,%.6f\n", x0 + (static_cast<double>(i) + 0.5) / ppd,
                   u_sum[centre * n0 + i] / samples, sum / rows / samples);
    }
    std::fclose(pf);
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  std::printf("{\"cells\": %lld, \"steps\": %ld, \"wall_s\": %.2f, \"ns_per_cell_step\": %.2f, "
              "\"ppd\": %g, \"threads\": %d}\n",
              static_cast<long long>(s.grid().cells()), steps, wall,
              wall * 1e9 / static_cast<double>(steps) / static_cast<double>(s.grid().cells()), ppd,
              threads);
  return 0;
}
