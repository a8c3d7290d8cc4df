#include "flight/cfd_hover.hpp"

#include "flight/modes.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

namespace wb {

namespace {

using V2 = Eigen::Vector2d;

struct Stopped {};  // the stop callback said so
struct FlowFailed { // the flow or the beam failed
  std::string why;
};

Eigen::Vector3d as_vector(const FlapControls &c) {
  return {c.amplitude_rad, c.stroke_plane_rad, c.offset_rad};
}
FlapControls as_controls(const Eigen::Vector3d &v) {
  FlapControls c;
  c.amplitude_rad = v[0];
  c.stroke_plane_rad = v[1];
  c.offset_rad = v[2];
  return c;
}

// mean loads over the last `n` recorded cycles
struct Means {
  Real X = 0, Z = 0, M = 0;
};
Means last_means(const FlexibleWingFlow &w, int n) {
  Means m;
  const auto &cy = w.cycles();
  const int k = std::min<int>(n, static_cast<int>(cy.size()));
  for (int i = 0; i < k; ++i) {
    const auto &c = cy[cy.size() - 1 - static_cast<std::size_t>(i)];
    m.X += c.mean_X_N / k;
    m.Z += c.mean_Z_N / k;
    m.M += c.mean_M_N_m / k;
  }
  return m;
}

// the most cycles trim() runs: the Jacobian's 3 columns and its base, every Newton iteration
// and the re-evaluation of the best controls, settle + average cycles each
long long trim_cycle_bound(const CfdHoverOptions &o) {
  return static_cast<long long>(o.settle_cycles + o.average_cycles) * (5LL + o.max_trim_iterations);
}

class Runner {
public:
  Runner(const CfdHoverOptions &o, long long total_cycles) : o_(o), total_(total_cycles) {}

  // runs n cycles, reporting progress and checking the stop flag every cycle
  void cycles(FlexibleWingFlow &w, int n, const std::string &stage) {
    const int N = w.scales().steps_per_cycle;
    for (int i = 0; i < n; ++i) {
      for (int k = 0; k < N; ++k) {
        if (k % 64 == 0 && o_.stop && o_.stop())
          throw Stopped{};
        if (!w.step())
          throw FlowFailed{w.failure()};
      }
      ++done_;
      report(stage);
    }
  }

  long long done() const { return done_; }
  // the plan's bound counted cycles that will not run (a trim that converged early): the
  // progress fraction is over what is left, reported at once
  void drop(long long cycles, const std::string &stage) {
    if (cycles <= 0)
      return;
    total_ = std::max(done_, total_ - cycles);
    if (o_.stop && o_.stop()) // a stop asked for in the last report ends here, unreported
      throw Stopped{};
    report(stage);
  }

private:
  void report(const std::string &stage) const {
    if (o_.progress)
      o_.progress(stage, std::min<Real>(1, static_cast<Real>(done_) /
                                               static_cast<Real>(std::max<long long>(1, total_))));
  }

  const CfdHoverOptions &o_;
  long long total_;
  long long done_ = 0;
};

// residuals of seed 001's hover: r = (X / W, (-Z - W) / W, M / (W R))
Eigen::Vector3d residuals(const Means &m, Real W, Real R) {
  return {m.X / W, (-m.Z - W) / W, m.M / (W * R)};
}

struct Context {
  const FlexibleWingSetup &setup;
  const CfdHoverOptions &o;
  Runner &run;
};

// evaluation: continue from the current state with controls c blended in over the settle
// cycles, then average
Eigen::Vector3d evaluate(Context &cx, FlexibleWingFlow &w, const FlapControls &c,
                         const std::string &stage) {
  w.set_controls(c, cx.o.settle_cycles);
  cx.run.cycles(w, cx.o.settle_cycles + cx.o.average_cycles, stage);
  return residuals(last_means(w, cx.o.average_cycles), w.scales().weight_N, cx.setup.wing_length_m);
}

void trim(Context &cx, FlexibleWingFlow &w, CfdWingAnalysis &a, const std::string &stage) {
  const auto &o = cx.o;
  Eigen::Vector3d x = as_vector(w.controls());
  Eigen::Vector3d r =
      residuals(last_means(w, o.average_cycles), w.scales().weight_N, cx.setup.wing_length_m);
  a.trim_history.push_back({as_controls(x), r});
  auto done = [&](const Eigen::Vector3d &v) { return v.cwiseAbs().maxCoeff() < o.trim_tolerance; };
  if (done(r)) {
    a.trimmed = true;
    a.controls = as_controls(x);
    a.residuals = r;
    return;
  }
  // finite-difference Jacobian from the current state: every column and the base over the
  // same window from the same flow (the cycle-to-cycle variation of a 2D hover wake is larger
  // than a degree's effect, but it is nearly the same in runs from one flow state)
  Eigen::Matrix3d J;
  auto base = w.make_checkpoint();
  for (int j = 0; j < 3; ++j) {
    Eigen::Vector3d xp = x;
    xp[j] += o.jacobian_step_rad;
    const Eigen::Vector3d rp = evaluate(cx, w, as_controls(xp), stage + ": Jacobian");
    J.col(j) = rp;
    w.restore(*base);
  }
  r = evaluate(cx, w, as_controls(x), stage + ": Jacobian");
  for (int j = 0; j < 3; ++j)
    J.col(j) = (J.col(j) - r) / o.jacobian_step_rad;
  a.trim_history.push_back({as_controls(x), r});
  if (done(r)) {
    a.trimmed = true;
    a.controls = as_controls(x);
    a.residuals = r;
    return;
  }
  // Newton steps on a noisy map: the step limit halves whenever the largest residual grows,
  // and the result is the best evaluation seen (each residual is a cycle mean whose
  // cycle-to-cycle variation is a few per cent of the weight)
  Eigen::Vector3d best_x = x, best_r = r;
  Real limit = o.max_step_rad;
  for (int it = 0; it < o.max_trim_iterations; ++it) {
    Eigen::Vector3d dx = -J.fullPivLu().solve(r);
    const Real big = dx.cwiseAbs().maxCoeff();
    if (!std::isfinite(big))
      break;
    if (big > limit)
      dx *= limit / big;
    Eigen::Vector3d xn = x + dx;
    xn[0] = std::clamp(xn[0], 10 * kPi / 180, 89 * kPi / 180);
    xn[1] = std::clamp(xn[1], -60 * kPi / 180, 60 * kPi / 180);
    xn[2] = std::clamp(xn[2], -45 * kPi / 180, 45 * kPi / 180);
    const Eigen::Vector3d rn = evaluate(cx, w, as_controls(xn), stage);
    a.trim_history.push_back({as_controls(xn), rn});
    // Broyden's update of J from the step taken
    const Eigen::Vector3d s = xn - x;
    if (s.squaredNorm() > 0)
      J += ((rn - r) - J * s) * s.transpose() / s.squaredNorm();
    if (rn.cwiseAbs().maxCoeff() > r.cwiseAbs().maxCoeff())
      limit *= 0.5;
    x = xn;
    r = rn;
    if (r.cwiseAbs().maxCoeff() < best_r.cwiseAbs().maxCoeff()) {
      best_x = x;
      best_r = r;
    }
    if (done(r)) {
      a.trimmed = true;
      break;
    }
  }
  a.controls = as_controls(best_x);
  a.residuals = best_r;
  // continue from the best controls (the flow adapts over the settle cycles); the residuals
  // are then those of the state the derivatives start from
  if (best_x != x) {
    a.residuals = evaluate(cx, w, a.controls, stage + ": best");
    a.trim_history.push_back({a.controls, a.residuals});
  }
  a.trimmed = done(a.residuals);
}

// mean body-axis loads with the body in a perturbed state over the settle and averaging
// cycles, from checkpoint cp: a velocity as a wind (the body held, the air moving at -V:
// Galilean, and the wing stays in the box), a pitch rate as the body turning about its centre
// of mass from the trim attitude
Means perturbed(Context &cx, FlexibleWingFlow &w, const FlexibleWingFlow::Checkpoint &cp, Real du,
                Real dw, Real dq, const std::string &stage, std::vector<std::vector<V2>> *chords) {
  w.restore(cp);
  const auto &o = cx.o;
  BodyPlaneState s = w.body();
  s.u_m_s = s.w_m_s = 0;
  s.q_rad_s = dq; // from the trim attitude, continuously
  w.set_body(s, BodyMode::kPrescribed);
  // body-axis velocity (du forward, dw down) as the opposite wind in the global plane
  const Real c = std::cos(s.theta_rad), sn = std::sin(s.theta_rad);
  w.set_wind(-V2(c * du + sn * dw, sn * du - c * dw));
  cx.run.cycles(w, o.derivative_settle_cycles + o.derivative_average_cycles, stage);
  if (chords)
    *chords = w.cycle_chords();
  const Means m = last_means(w, o.derivative_average_cycles);
  w.set_wind(V2::Zero());
  return m;
}

void snapshots(const FlexibleWingFlow &w, const std::vector<std::vector<V2>> &cycle, int n,
               std::vector<std::vector<V2>> &out) {
  out.clear();
  const int N = static_cast<int>(cycle.size());
  for (int k = 0; k < n; ++k) {
    // step index whose end time is phase k / n: step j ends at tau = (j + 1) / N
    int j = static_cast<int>(std::lround(static_cast<Real>(k) * N / n)) - 1;
    if (j < 0)
      j += N;
    std::vector<V2> pts = cycle[static_cast<std::size_t>(j)];
    const auto &b = w.cycle_samples()[static_cast<std::size_t>(j)].body;
    for (auto &p : pts)
      p -= V2(b.x_m, b.y_m);
    out.push_back(std::move(pts));
  }
}

// the nine derivatives (flight/stability order, SI) by central differences from checkpoint
// cp; the +du case's chords go to a.perturbed_chords when `keep_chords`
Derivatives9 derivatives_from(Context &cx, FlexibleWingFlow &w,
                              const FlexibleWingFlow::Checkpoint &cp, CfdWingAnalysis &a,
                              bool keep_chords, const std::string &start) {
  const auto &o = cx.o;
  const auto &S = cx.setup;
  const Real du = o.velocity_fraction * w.scales().reference_velocity_m_s;
  const Real dq = o.rate_fraction * 2 * kPi * S.frequency_hz;
  Means plus[3], minus[3];
  std::vector<std::vector<V2>> chords;
  const char *names[3] = {"u", "w", "q"};
  for (int v = 0; v < 3; ++v) {
    for (int sign : {1, -1}) {
      const Real d = sign * (v < 2 ? du : dq);
      const std::string stage = std::string(a.flexible ? "flexible" : "rigid") +
                                " wing: derivatives in " + names[v] + start;
      const bool keep = keep_chords && v == 0 && sign > 0;
      const Means m = perturbed(cx, w, cp, v == 0 ? d : 0, v == 1 ? d : 0, v == 2 ? d : 0, stage,
                                keep ? &chords : nullptr);
      (sign > 0 ? plus : minus)[v] = m;
      if (keep)
        snapshots(w, chords, o.chord_snapshots, a.perturbed_chords);
    }
  }
  Derivatives9 D{};
  for (int v = 0; v < 3; ++v) {
    const Real d = 2 * (v < 2 ? du : dq);
    D[static_cast<std::size_t>(v)] = (plus[v].X - minus[v].X) / d;
    D[static_cast<std::size_t>(3 + v)] = (plus[v].Z - minus[v].Z) / d;
    D[static_cast<std::size_t>(6 + v)] = (plus[v].M - minus[v].M) / d;
  }
  return D;
}

void derivatives(Context &cx, FlexibleWingFlow &w, CfdWingAnalysis &a) {
  const auto &o = cx.o;
  const auto &S = cx.setup;
  const int n = o.derivative_starts;
  const std::string name = a.flexible ? "flexible wing" : "rigid wing";
  auto cp0 = w.make_checkpoint();
  a.derivative_samples.clear();
  std::unique_ptr<FlexibleWingFlow::Checkpoint> next;
  for (int k = 0; k < n; ++k) {
    const FlexibleWingFlow::Checkpoint &cp = k == 0 ? *cp0 : *next;
    const std::string start =
        n > 1 ? " (start " + std::to_string(k + 1) + " of " + std::to_string(n) + ")" : "";
    a.derivative_samples.push_back(derivatives_from(cx, w, cp, a, k == 0, start));
    if (k + 1 < n) {
      // the next start: one more hover cycle from this one (the trimmed controls, body held)
      w.restore(cp);
      cx.run.cycles(w, 1, name + ": hover to the next derivative start");
      next = w.make_checkpoint();
    }
  }
  // the mean over the starts and the standard error of that mean
  for (std::size_t i = 0; i < 9; ++i) {
    Real mean = 0;
    for (const auto &d : a.derivative_samples)
      mean += d[i] / n;
    Real ss = 0;
    for (const auto &d : a.derivative_samples)
      ss += (d[i] - mean) * (d[i] - mean);
    a.derivatives[i] = mean;
    a.derivative_std_error[i] = n > 1 ? std::sqrt(ss / (n - 1) / n) : 0;
  }
  if (n == 1)
    a.derivative_samples.clear();
  for (std::size_t i = 0; i < 9; ++i) {
    const Real scale = i < 6 ? S.mass_kg : S.Iyy_kg_m2;
    a.derivatives_per_mass[i] = a.derivatives[i] / scale;
    a.derivative_std_error_per_mass[i] = a.derivative_std_error[i] / scale;
  }
  BodyRates ref; // hover: u0 = w0 = 0
  a.A = longitudinal_matrix(a.derivatives, S.mass_kg, S.Iyy_kg_m2, ref, 0, S.gravity_m_s2);
  a.modes = analyse_modes(a.A, S.frequency_hz, 1e-9 * a.A.cwiseAbs().maxCoeff());
  a.max_real_part_per_s = -1e300;
  a.unstable_oscillatory_pairs = 0;
  for (const auto &m : a.modes) {
    a.max_real_part_per_s = std::max(a.max_real_part_per_s, m.eigenvalue.real());
    if (m.kind == ModeKind::kUnstableOscillation)
      ++a.unstable_oscillatory_pairs;
  }
  a.stable = a.max_real_part_per_s < 0;
  w.restore(*cp0);
}

void free_flight(Context &cx, FlexibleWingFlow &w, CfdWingAnalysis &a) {
  if (cx.o.free_flight_cycles <= 0)
    return;
  auto cp = w.make_checkpoint();
  BodyPlaneState s = w.body();
  s.u_m_s = s.w_m_s = s.q_rad_s = 0;
  w.set_body(s, BodyMode::kFree);
  for (int k = 0; k < cx.o.free_flight_cycles; ++k) {
    cx.run.cycles(w, 1, std::string(a.flexible ? "flexible" : "rigid") + " wing: free flight");
    a.free_flight.push_back({k, w.body()});
  }
  w.restore(*cp);
}

// everything for one wing, from rest
void analyse_wing(Context &cx, const FlexibleWingSetup &setup, const FlapControls &c0, bool do_trim,
                  CfdWingAnalysis &a) {
  const auto &o = cx.o;
  a.flexible = setup.flexible;
  FlexibleWingFlow w(setup, c0);
  const std::string name = a.flexible ? "flexible wing" : "rigid wing";
  cx.run.cycles(w, o.startup_cycles, name + ": start from rest");
  a.controls = c0;
  if (do_trim) {
    // cfd_hover_cycles counts every trim iteration; give back the ones not used
    const long long before = cx.run.done();
    trim(cx, w, a, name + ": trim");
    cx.run.drop(trim_cycle_bound(o) - (cx.run.done() - before), name + ": trim done");
  } else {
    a.residuals =
        residuals(last_means(w, o.average_cycles), w.scales().weight_N, setup.wing_length_m);
    a.trimmed = a.residuals.cwiseAbs().maxCoeff() < o.trim_tolerance;
    a.trim_history.push_back({c0, a.residuals});
  }
  a.hover = w.cycles().back();
  a.hover_samples = w.cycle_samples();
  a.snapshot_tau.clear();
  for (int k = 0; k < o.chord_snapshots; ++k)
    a.snapshot_tau.push_back(static_cast<Real>(k) / o.chord_snapshots);
  snapshots(w, w.cycle_chords(), o.chord_snapshots, a.hover_chords);
  if (o.derivatives)
    derivatives(cx, w, a);
  free_flight(cx, w, a);
  a.mean_subiterations =
      static_cast<Real>(w.work_flow_steps()) / static_cast<Real>(std::max(1LL, w.work_steps()));
  a.max_residual = w.work_max_residual();
  a.steps = w.work_steps();
  a.done = true;
}

} // namespace

long long cfd_hover_cycles(const CfdHoverOptions &o) {
  const long long deriv = o.derivative_settle_cycles + o.derivative_average_cycles;
  long long per_wing = o.startup_cycles;
  if (o.trim)
    per_wing += trim_cycle_bound(o);
  // every start runs the six cases; each start after the first one hover cycle before
  const long long starts = std::clamp(o.derivative_starts, 1, 64);
  const long long deriv_all = starts * 6 * deriv + (starts - 1);
  if (o.derivatives)
    per_wing += deriv_all;
  per_wing += std::max(0, o.free_flight_cycles);
  long long total = per_wing;
  if (o.rigid_comparison) {
    long long rigid =
        o.startup_cycles + (o.derivatives ? deriv_all : 0) + std::max(0, o.free_flight_cycles);
    if (o.trim && o.trim_rigid)
      rigid += trim_cycle_bound(o);
    total += rigid;
  }
  return total;
}

CfdHoverResult analyse_cfd_hover(const FlexibleWingSetup &setup, const FlapControls &initial,
                                 const CfdHoverOptions &options) {
  const auto t0 = std::chrono::steady_clock::now();
  CfdHoverResult res;
  CfdHoverOptions o = options;
  o.startup_cycles = std::max(1, o.startup_cycles);
  o.settle_cycles = std::max(0, o.settle_cycles);
  o.average_cycles = std::max(1, o.average_cycles);
  o.derivative_settle_cycles = std::max(0, o.derivative_settle_cycles);
  o.derivative_average_cycles = std::max(1, o.derivative_average_cycles);
  o.derivative_starts = std::clamp(o.derivative_starts, 1, 64);
  o.chord_snapshots = std::clamp(o.chord_snapshots, 1, 64);
  Runner run(o, cfd_hover_cycles(o));
  Context cx{setup, o, run};
  FlexibleWingSetup flex = setup;
  flex.flexible = true;
  {
    FlexibleWingFlow probe(flex, initial); // validates the setup and gives the scales
    res.scales = probe.scales();
  }
  try {
    analyse_wing(cx, flex, initial, o.trim, res.flexible);
    if (o.rigid_comparison) {
      // the rigid wing flies the flexible wing's passive pitch of its hover cycle
      FlexibleWingSetup rigid = setup;
      rigid.flexible = false;
      const auto &hs = res.flexible.hover_samples;
      const std::size_t N = hs.size();
      rigid.pitch_schedule_rad.assign(N, 0);
      // sample j ends at tau = (j + 1) / N: the schedule's knot k = (j + 1) mod N
      for (std::size_t j = 0; j < N; ++j)
        rigid.pitch_schedule_rad[(j + 1) % N] = hs[j].passive_pitch_rad;
      analyse_wing(cx, rigid, res.flexible.controls, o.trim && o.trim_rigid, res.rigid);
    }
    res.ok = true;
  } catch (const Stopped &) {
    res.failure = "stopped";
  } catch (const FlowFailed &f) {
    res.failure = f.why;
  }
  res.wall_s = std::chrono::duration<Real>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

} // namespace wb
