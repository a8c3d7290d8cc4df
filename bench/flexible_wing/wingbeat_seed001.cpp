// wb_seed001_hover: seed 001's flexible-versus-rigid hover comparison from the 2D
// Navier-Stokes strip (flight/cfd_hover.hpp), as a recorded validation command
// (docs/CFD.md "Flexible wing", tests/validation/recorded/flexible_wing.md).
//
//   wb_seed001_hover [--ppd N] [--ratio F] [--startup N] [--settle N] [--average N]
//                    [--derivative-settle N] [--derivative-average N] [--du F] [--dq F]
//                    [--alt-iyy I] [--no-trim] [--trim-iterations N] [--free-flight N] [--no-rigid]
//                    [--threads N] [--width C] [--height C] [--hinge-height F] [--sponge C]
//                    [--sponge-time S] [--vorticity-sponge 0|1] [--starts N] out.md
//
// --starts N repeats the derivative cases from N successive hover cycles (mean and standard
// error of the mean; CfdHoverOptions::derivative_starts).
//
// Writes a markdown report: trim, the nine derivatives of each wing beside seed 001's, the
// eigenvalues (also with I_yy = --alt-iyy, 5.1e-13 kg m^2 by default; 0 leaves that out) and
// the wall time; progress goes to stderr.
#include "flight/cfd_hover.hpp"
#include "flight/modes.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

using namespace wb;

namespace {

constexpr Real kDeg = 180 / kPi;

void wing_rows(std::FILE *f, const char *name, const CfdWingAnalysis &a, const FlexibleWingSetup &S,
               Real alt_Iyy) {
  std::fprintf(f, "\n### %s wing\n\n", name);
  std::fprintf(f,
               "- trimmed: %s; Z = %.2f deg, beta = %.2f deg, zeta_phi = %.2f deg; residuals "
               "X/W %.4f, (-Z-W)/W %.4f, M/(W R) %.4f\n",
               a.trimmed ? "yes" : "no", a.controls.amplitude_rad * kDeg,
               a.controls.stroke_plane_rad * kDeg, a.controls.offset_rad * kDeg, a.residuals[0],
               a.residuals[1], a.residuals[2]);
  std::fprintf(f, "- passive pitch over the hover cycle: %.1f to %.1f deg; max |v_TE|/c %.2f\n",
               a.hover.pitch_min_rad * kDeg, a.hover.pitch_max_rad * kDeg,
               a.hover.max_te_deflection_over_chord);
  std::fprintf(f,
               "- sub-iterations per step %.3f, largest interface residual %.2g chords, "
               "%lld steps\n",
               a.mean_subiterations, a.max_residual, a.steps);
  std::fprintf(f, "- trim history:");
  for (const auto &t : a.trim_history)
    std::fprintf(f, " (%.2f, %.2f, %.2f | %.3f, %.3f, %.3f)", t.controls.amplitude_rad * kDeg,
                 t.controls.stroke_plane_rad * kDeg, t.controls.offset_rad * kDeg, t.residuals[0],
                 t.residuals[1], t.residuals[2]);
  const bool spread = !a.derivative_samples.empty();
  std::fprintf(f,
               "\n\n| derivative | value | unit | per mass (X, Z over m; M over I_yy) |%s\n"
               "|---|---|---|---|%s\n",
               spread ? " standard error of the mean, per mass | per start, per mass |" : "",
               spread ? "---|---|" : "");
  for (int i = 0; i < 9; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const Real scale = i < 6 ? S.mass_kg : S.Iyy_kg_m2;
    std::fprintf(f, "| %s | %.4g | %s | %.4g |", kLongitudinalDerivativeNames[i], a.derivatives[k],
                 kLongitudinalDerivativeUnits[i], a.derivatives_per_mass[k]);
    if (spread) {
      std::fprintf(f, " %.3g |", a.derivative_std_error_per_mass[k]);
      for (const auto &d : a.derivative_samples)
        std::fprintf(f, " %.4g", d[k] / scale);
      std::fprintf(f, " |");
    }
    std::fprintf(f, "\n");
  }
  std::fprintf(f, "\nEigenvalues of A (seed 001 eq. 2.4), 1/s and per wingbeat:\n\n");
  for (const auto &m : a.modes)
    std::fprintf(f, "- %.4g %s %.4gi 1/s (%.4g %s %.4gi per wingbeat): %s\n", m.eigenvalue.real(),
                 m.conjugate_pair ? "±" : "+", std::abs(m.eigenvalue.imag()),
                 m.eigenvalue_per_cycle.real(), m.conjugate_pair ? "±" : "+",
                 std::abs(m.eigenvalue_per_cycle.imag()), to_string(m.kind).c_str());
  std::fprintf(f, "\nstable: %s; unstable oscillatory pairs: %d\n", a.stable ? "yes" : "no",
               a.unstable_oscillatory_pairs);
  if (alt_Iyy > 0) {
    // the same force and moment derivatives with another body inertia: M over I_yy and the
    // modes change, the loads do not (the derivative cases hold the body)
    const Eigen::Matrix4d A =
        longitudinal_matrix(a.derivatives, S.mass_kg, alt_Iyy, BodyRates{}, 0, S.gravity_m_s2);
    const auto modes = analyse_modes(A, S.frequency_hz, 1e-9 * A.cwiseAbs().maxCoeff());
    std::fprintf(f,
                 "\nWith I_yy = %.3g kg m^2 instead: M_u/I_yy %.4g, M_w/I_yy %.4g, M_q/I_yy %.4g; "
                 "eigenvalues [1/s]:",
                 alt_Iyy, a.derivatives[6] / alt_Iyy, a.derivatives[7] / alt_Iyy,
                 a.derivatives[8] / alt_Iyy);
    Real big = -1e300;
    for (const auto &m : modes) {
      std::fprintf(f, " %.4g %s %.4gi;", m.eigenvalue.real(), m.conjugate_pair ? "±" : "+",
                   std::abs(m.eigenvalue.imag()));
      big = std::max(big, m.eigenvalue.real());
    }
    std::fprintf(f, " stable: %s\n", big < 0 ? "yes" : "no");
  }
  if (!a.free_flight.empty()) {
    std::fprintf(f, "\nFree flight from the trimmed hover (end of each cycle):\n\n"
                    "| cycle | x [mm] | y [mm] | theta [deg] | u [m/s] | w [m/s] | q [rad/s] |\n"
                    "|---|---|---|---|---|---|---|\n");
    for (const auto &c : a.free_flight)
      std::fprintf(f, "| %d | %.4f | %.4f | %.3f | %.4f | %.4f | %.4f |\n", c.cycle + 1,
                   c.body.x_m * 1e3, c.body.y_m * 1e3, c.body.theta_rad * kDeg, c.body.u_m_s,
                   c.body.w_m_s, c.body.q_rad_s);
  }
}

} // namespace

int main(int argc, char **argv) {
  FlexibleWingSetup s;
  CfdHoverOptions o;
  const char *out = nullptr;
  // a fruit fly's pitch inertia, m L^2 / 12 for a 2.5 mm body; seed 001's printed 5.1e-9
  // read as kg cm^2 (docs/CFD.md "Flexible wing")
  Real alt_Iyy = 5.1e-13;
  for (int i = 1; i < argc; ++i) {
    auto next = [&]() -> const char * {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", argv[i]);
        std::exit(2);
      }
      return argv[++i];
    };
    if (!std::strcmp(argv[i], "--ppd"))
      s.cells_per_chord = std::atoi(next());
    else if (!std::strcmp(argv[i], "--ratio"))
      s.frequency_ratio = std::atof(next());
    else if (!std::strcmp(argv[i], "--startup"))
      o.startup_cycles = std::atoi(next());
    else if (!std::strcmp(argv[i], "--settle"))
      o.settle_cycles = std::atoi(next());
    else if (!std::strcmp(argv[i], "--average"))
      o.average_cycles = std::atoi(next());
    else if (!std::strcmp(argv[i], "--derivative-settle"))
      o.derivative_settle_cycles = std::atoi(next());
    else if (!std::strcmp(argv[i], "--derivative-average"))
      o.derivative_average_cycles = std::atoi(next());
    else if (!std::strcmp(argv[i], "--starts"))
      o.derivative_starts = std::atoi(next());
    else if (!std::strcmp(argv[i], "--du"))
      o.velocity_fraction = std::atof(next());
    else if (!std::strcmp(argv[i], "--dq"))
      o.rate_fraction = std::atof(next());
    else if (!std::strcmp(argv[i], "--alt-iyy"))
      alt_Iyy = std::atof(next());
    else if (!std::strcmp(argv[i], "--no-trim"))
      o.trim = false;
    else if (!std::strcmp(argv[i], "--trim-iterations"))
      o.max_trim_iterations = std::atoi(next());
    else if (!std::strcmp(argv[i], "--free-flight"))
      o.free_flight_cycles = std::atoi(next());
    else if (!std::strcmp(argv[i], "--no-rigid"))
      o.rigid_comparison = false;
    else if (!std::strcmp(argv[i], "--threads"))
      s.threads = std::atoi(next());
    else if (!std::strcmp(argv[i], "--width"))
      s.domain_width_chords = std::atof(next());
    else if (!std::strcmp(argv[i], "--height"))
      s.domain_height_chords = std::atof(next());
    else if (!std::strcmp(argv[i], "--hinge-height"))
      s.hinge_height_fraction = std::atof(next());
    else if (!std::strcmp(argv[i], "--sponge"))
      s.sponge_chords = std::atof(next());
    else if (!std::strcmp(argv[i], "--sponge-time"))
      s.sponge_time_s = std::atof(next());
    else if (!std::strcmp(argv[i], "--vorticity-sponge"))
      s.vorticity_sponge = std::atoi(next()) != 0;
    else if (argv[i][0] == '-') {
      std::fprintf(stderr, "unknown option %s\n", argv[i]);
      return 2;
    } else
      out = argv[i];
  }
  if (!out) {
    std::fprintf(stderr, "usage: wb_seed001_hover [options] out.md (see the source)\n");
    return 2;
  }
  o.progress = [](const std::string &stage, Real fr) {
    static std::string last;
    if (stage != last)
      std::fprintf(stderr, "[%3.0f%%] %s\n", 100 * fr, stage.c_str());
    last = stage;
  };
  CfdHoverResult r;
  try {
    r = analyse_cfd_hover(s, FlapControls{}, o);
  } catch (const std::exception &e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  std::FILE *f = std::fopen(out, "w");
  if (!f) {
    std::fprintf(stderr, "cannot write %s\n", out);
    return 1;
  }
  const auto &sc = r.scales;
  std::fprintf(f, "## Seed 001 hover from the 2D strip: %d cells per chord, f/f1 = %.3f\n\n",
               s.cells_per_chord, sc.frequency_ratio);
  std::fprintf(f,
               "U = %.4g m/s, Re = %.1f, k = %.4f, E = %.3g Pa, Pi0 = %.4g, Pi1 = %.4g; grid "
               "%d x %d, %d steps per cycle; startup %d, settle %d, average %d cycles; "
               "derivatives: settle %d, average %d cycles, %d start(s), du = %.3g U, dq = %.3g x 2 "
               "pi f; "
               "wall %.0f s%s%s\n",
               sc.reference_velocity_m_s, sc.reynolds, sc.reduced_frequency, sc.youngs_modulus_Pa,
               sc.pi0, sc.pi1, sc.cells_x, sc.cells_y, sc.steps_per_cycle, o.startup_cycles,
               o.settle_cycles, o.average_cycles, o.derivative_settle_cycles,
               o.derivative_average_cycles, o.derivative_starts, o.velocity_fraction,
               o.rate_fraction, r.wall_s, r.ok ? "" : "; FAILED: ", r.ok ? "" : r.failure.c_str());
  char eta[64] = "0.1 w / U (the solver's default)";
  if (s.sponge_time_s > 0)
    std::snprintf(eta, sizeof eta, "%.3g s", s.sponge_time_s);
  std::fprintf(f,
               "\nBox %.4g x %.4g chords, hinge at %.3g of the height, %s sponge %.3g chords "
               "with eta_sp %s\n",
               s.domain_width_chords, s.domain_height_chords, s.hinge_height_fraction,
               s.vorticity_sponge ? "vorticity" : "velocity", s.sponge_chords, eta);
  if (r.flexible.done)
    wing_rows(f, "Flexible", r.flexible, s, alt_Iyy);
  if (r.rigid.done)
    wing_rows(f, "Rigid (the flexible wing's hover pitch schedule)", r.rigid, s, alt_Iyy);
  if (r.flexible.done && r.rigid.done) {
    std::fprintf(f, "\n### Against seed 001 (f/f1 = 0.41; units as printed)\n\n"
                    "| | flexible | rigid | flexible / rigid | seed 001 flexible | seed 001 rigid "
                    "| seed 001 ratio |\n|---|---|---|---|---|---|---|\n");
    const Real xf = r.flexible.derivatives_per_mass[0], xr = r.rigid.derivatives_per_mass[0];
    const Real mf = r.flexible.derivatives_per_mass[8], mr = r.rigid.derivatives_per_mass[8];
    // "value ± standard error" when the derivatives come from several starts
    auto pm = [](const CfdWingAnalysis &a, std::size_t i) {
      char buf[64];
      if (a.derivative_samples.empty())
        std::snprintf(buf, sizeof buf, "%.4g", a.derivatives_per_mass[i]);
      else
        std::snprintf(buf, sizeof buf, "%.4g ± %.2g", a.derivatives_per_mass[i],
                      a.derivative_std_error_per_mass[i]);
      return std::string(buf);
    };
    std::fprintf(f, "| X_u/m [1/s] | %s | %s | %.3g | -120.3 | -19.0 | 6.33 |\n",
                 pm(r.flexible, 0).c_str(), pm(r.rigid, 0).c_str(), xf / xr);
    std::fprintf(f,
                 "| M_q/I_yy [1/s per rad/s] | %s | %s | %.3g | -114.4 | -66.3 | "
                 "1.73 |\n",
                 pm(r.flexible, 8).c_str(), pm(r.rigid, 8).c_str(), mf / mr);
    std::fprintf(f,
                 "| largest real part [1/s] | %.4g | %.4g | | < 0 (all stable) | > 0 "
                 "(unstable pair) | |\n",
                 r.flexible.max_real_part_per_s, r.rigid.max_real_part_per_s);
  }
  std::fclose(f);
  return r.ok ? 0 : 1;
}
