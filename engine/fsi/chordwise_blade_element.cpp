#include "fsi/chordwise_blade_element.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace wb {

// The feathering program the aerodynamics see: the prescribed eta plus the passive angle
// delta of the chord, which the coupling sets before every evaluation.
class ChordwiseBladeElement::PassivePitch final : public AngleProgram {
public:
  explicit PassivePitch(AngleProgramPtr base) : base_(std::move(base)) {}
  Jet eval(Real t_s) const override {
    Jet j = base_->eval(t_s);
    j += delta_;
    return j;
  }
  void set(const Jet &delta) { delta_ = delta; }

private:
  AngleProgramPtr base_;
  Jet delta_;
};

namespace {

[[noreturn]] void bad(const std::string &field, const std::string &message) {
  throw SimError(ErrorKind::kInvalidInput, "/chordwise/" + field, message);
}

bool positive(Real x) { return std::isfinite(x) && x > 0; }
bool finite(const Vec3 &v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

} // namespace

DriveState section_drive(const WingState &rigid, Real r_m, Real chord_m, Real axis_over_chord,
                         Real frequency_hz) {
  // chordwise offsets xi are measured from the axis towards the leading edge: LE at x0 c,
  // TE at (x0 - 1) c; the beam's transverse axis is -e_n
  const Vec3 a_le = rigid.point_acceleration(r_m, axis_over_chord * chord_m);
  const Vec3 a_te = rigid.point_acceleration(r_m, (axis_over_chord - 1) * chord_m);
  const Real scale = 1 / (chord_m * frequency_hz * frequency_hz); // [m/s^2] -> over c f^2
  DriveState d;
  d.d2h = -a_le.dot(rigid.e_n) * scale;
  d.d2theta = -(a_te - a_le).dot(rigid.e_n) * scale;
  return d;
}

void chord_load_distribution(Real F, Real M, Real c, Real q, ChordLoadDistribution distribution,
                             std::span<Real> out) {
  const std::size_t n = out.size();
  if (n == 0)
    return;
  const Real a = distribution == ChordLoadDistribution::kUniform ? F : 4 * F - 6 * M / c;
  const Real b = distribution == ChordLoadDistribution::kUniform ? 0 : 12 * M / c - 6 * F;
  for (std::size_t i = 0; i < n; ++i) {
    const Real x = n == 1 ? 0 : static_cast<Real>(i) / static_cast<Real>(n - 1);
    out[i] = (a + b * x) / (c * q);
  }
}

ChordwiseBladeElement::ChordwiseBladeElement(const Wing &wing, const AeroOptions &aero,
                                             const WingAngles &angles, const BodyMotion &body,
                                             const Vec3 &hinge_right_body_m, Real frequency_hz,
                                             const ChordwiseOptions &options)
    : opt_(options), f_(frequency_hz) {
  if (!positive(frequency_hz))
    bad("frequency_hz", "the flapping frequency must be positive and finite [Hz]");
  if (!positive(opt_.youngs_modulus_Pa))
    bad("youngs_modulus_Pa", "Young's modulus must be positive and finite [Pa]");
  if (!positive(opt_.thickness_over_chord))
    bad("thickness_over_chord", "the thickness ratio h_s / c must be positive and finite");
  if (!positive(opt_.wing_density_kg_m3))
    bad("wing_density_kg_m3", "the wing density must be positive and finite [kg/m^3]");
  if (opt_.steps_per_cycle < 20 || opt_.steps_per_cycle > 1000000)
    bad("steps_per_cycle", "steps per cycle must lie in [20, 1e6]");
  if (wing.blades.empty() || !positive(wing.length_m))
    bad("wing", "the wing needs a length and at least one blade");
  if (!positive(aero.air_density_kg_m3))
    bad("air_density_kg_m3", "the air density must be positive and finite [kg/m^3]");
  if (!angles.phi || !angles.theta || !angles.eta)
    bad("angles", "the stroke, deviation and feathering programs are all required");

  // representative section: the blade nearest r2 (the one BladeElementModel reports)
  ChordwiseScales &s = scales_;
  s.r2_m = wing.radius_of_moment(2) * wing.length_m;
  Real best = std::numeric_limits<Real>::infinity();
  for (std::size_t j = 0; j < wing.blades.size(); ++j)
    if (std::abs(wing.blades[j].r_m - s.r2_m) < best) {
      best = std::abs(wing.blades[j].r_m - s.r2_m);
      s.blade = j;
    }
  const Blade &rep = wing.blades[s.blade];
  s.r_m = rep.r_m;
  s.chord_m = rep.chord_m;
  s.axis_over_chord = rep.axis_over_chord;
  rep_dr_m_ = rep.dr_m;
  if (!positive(s.chord_m) || !positive(rep_dr_m_))
    bad("wing", "the blade at r2 needs a positive chord and width");

  // seed 001: U = 2 pi f r2 Z, Z half the peak-to-peak stroke amplitude
  Real lo = std::numeric_limits<Real>::infinity(), hi = -lo;
  for (int i = 0; i < 2000; ++i) {
    const Real v = angles.phi->eval(i / (2000 * frequency_hz)).v;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  s.stroke_amplitude_rad = 0.5 * (hi - lo);
  if (!positive(s.stroke_amplitude_rad))
    bad("angles", "the stroke program needs an amplitude (it sets U = 2 pi f r2 Z)");
  s.reference_velocity_m_s = 2 * kPi * frequency_hz * s.r2_m * s.stroke_amplitude_rad;
  s.reduced_frequency = reduced_frequency(frequency_hz, s.chord_m, s.reference_velocity_m_s);
  s.density_ratio = opt_.wing_density_kg_m3 / aero.air_density_kg_m3;
  s.pi0 = beam_pi0(s.density_ratio, opt_.thickness_over_chord, s.reduced_frequency);
  s.pi1 = beam_pi1(opt_.youngs_modulus_Pa, opt_.thickness_over_chord, aero.air_density_kg_m3,
                   s.reference_velocity_m_s);
  s.dynamic_pressure_Pa =
      aero.air_density_kg_m3 * s.reference_velocity_m_s * s.reference_velocity_m_s;

  BeamParams bp;
  bp.elements = opt_.elements;
  bp.pi0 = s.pi0;
  bp.pi1 = s.pi1;
  bp.leading_edge = opt_.leading_edge;
  bp.hinge_stiffness = opt_.hinge_stiffness;
  bp.rayleigh_mass = opt_.rayleigh_mass;
  bp.rayleigh_stiffness = opt_.rayleigh_stiffness;
  bp.spectral_radius = opt_.spectral_radius;
  bp.dtau = 1.0 / opt_.steps_per_cycle;
  {
    // seed 001's f1: the clamped-free chord in vacuum, whatever the leading-edge condition
    BeamParams cp = bp;
    cp.leading_edge = LeadingEdge::kClamped;
    cp.hinge_stiffness = 0;
    const Real w1 = ChordwiseBeam(cp).natural_frequencies(1)[0]; // rad per tau
    s.first_frequency_hz = w1 / (2 * kPi) * frequency_hz;
    s.frequency_ratio = frequency_hz / s.first_frequency_hz;
  }

  dt_ = 1.0 / (frequency_hz * opt_.steps_per_cycle);
  rigid_motion_ = std::make_unique<WingMotion>(angles, body, hinge_right_body_m);
  for (PerWing &w : wing_) {
    w.pitch = std::make_shared<PassivePitch>(angles.eta);
    WingAngles a = angles;
    a.eta = w.pitch;
    w.aero_motion = std::make_unique<WingMotion>(a, body, hinge_right_body_m);
    w.bem = std::make_unique<BladeElementModel>(wing, aero);
    w.beam = std::make_unique<ChordwiseBeam>(bp);
    w.forces.resize(w.bem->blade_count());
    w.load.assign(static_cast<std::size_t>(w.beam->node_count()), 0.0);
  }

  // start: the quasi-static deflection of t = 0, iterated with the aerodynamics it changes
  const bool can_static = opt_.leading_edge == LeadingEdge::kClamped || opt_.hinge_stiffness > 0;
  for (int side = 0; side < 2; ++side) {
    PerWing &w = wing_[side];
    const Side sd = static_cast<Side>(side);
    rigid_motion_->state(0, sd, w.ws_rigid);
    const DriveState drive =
        section_drive(w.ws_rigid, s.r_m, s.chord_m, s.axis_over_chord, frequency_hz);
    Jet delta;
    for (int it = 0; it < (can_static ? 5 : 1); ++it) {
      aero_and_load(w, sd, 0, delta);
      if (can_static) {
        w.beam->set_quasi_static_state(drive, w.load);
        delta = Jet{passive_jet_s(*w.beam).v, 0, 0};
      } else {
        w.beam->set_state({}, {}, drive, w.load);
      }
    }
  }
  record();
  cycle_steps_.resize(static_cast<std::size_t>(opt_.steps_per_cycle));
  for (auto &v : prev_cycle_delta_)
    v.assign(static_cast<std::size_t>(opt_.steps_per_cycle), 0.0);
}

void ChordwiseBladeElement::aero_and_load(PerWing &w, Side side, Real t, const Jet &delta) {
  w.pitch->set(delta);
  w.aero_motion->state(t, side, w.ws_aero);
  w.bem->evaluate(w.ws_aero, w.ld, &w.forces);
  // normal force per unit span of the r2 blade along e_n [N/m] and its moment about the LE
  const std::size_t j = scales_.blade;
  const BladeForces &bf = w.forces;
  const Real f_cp = (bf.trans_n[j] + bf.magnus_n[j]) / rep_dr_m_;
  const Real f_mid = (bf.rot_n[j] + bf.added_mass_n[j]) / rep_dr_m_;
  const Real x_cp =
      w.bem->options().center_of_pressure == AeroOptions::CenterOfPressure::kWhitneyWood2010
          ? 0.82 * w.ld.aoa_rep_rad / kPi + 0.05 // Whitney & Wood 2010 eq. 2.6
          : 0.25;
  const Real c = scales_.chord_m;
  const Real F = f_cp + f_mid, M = f_cp * x_cp * c + f_mid * 0.5 * c;
  // the beam's transverse axis is -e_n
  chord_load_distribution(-F, -M, c, scales_.dynamic_pressure_Pa, opt_.load_distribution, w.load);
}

Jet ChordwiseBladeElement::passive_jet_s(const ChordwiseBeam &b) const {
  const Jet j = opt_.passive_angle == PassiveAngle::kTrailingEdge
                    ? b.chord_line_angle()
                    : b.fitted_chord_angle(); // per unit tau
  return {j.v, j.d1 * f_, j.d2 * f_ * f_};
}

void ChordwiseBladeElement::record() {
  ChordwiseStep &o = current_;
  o.t_s = t_;
  o.tau = t_ * f_;
  o.f_aero_total_N.setZero();
  o.p_aero_W = o.p_inertial_W = 0;
  for (std::size_t i = 0; i < 2; ++i) {
    const PerWing &w = wing_[i];
    o.passive_pitch_rad[i] = passive_jet_s(*w.beam).v;
    o.te_deflection_over_chord[i] = w.beam->trailing_edge_deflection();
    o.aoa_rep_rad[i] = w.ld.aoa_rep_rad;
    o.f_aero_N[i] = w.ld.f_aero;
    o.f_aero_total_N += w.ld.f_aero;
    o.p_aero_W += w.ld.p_aero_W;
    o.p_inertial_W += w.ld.p_inertial_W;
  }
}

bool ChordwiseBladeElement::step() {
  if (!failure_.empty())
    return false;
  const Real t_new = t_ + dt_, dtau = 1.0 / opt_.steps_per_cycle;
  for (int side = 0; side < 2; ++side) {
    PerWing &w = wing_[side];
    const Side sd = static_cast<Side>(side);
    // explicit coupling: delta of t_{n+1} predicted from the beam at t_n (Taylor, second order)
    const Jet d = passive_jet_s(*w.beam);
    const Jet predicted{d.v + dt_ * d.d1 + 0.5 * dt_ * dt_ * d.d2, d.d1 + dt_ * d.d2,
                        opt_.passive_acceleration_in_aero ? d.d2 : 0};
    aero_and_load(w, sd, t_new, predicted);
    rigid_motion_->state(t_new, sd, w.ws_rigid);
    w.beam->step(
        dtau, section_drive(w.ws_rigid, scales_.r_m, scales_.chord_m, scales_.axis_over_chord, f_),
        w.load);
  }
  t_ = t_new;
  ++k_;
  record();
  const ChordwiseStep &o = current_;
  const bool good = finite(o.f_aero_total_N) && std::isfinite(o.p_aero_W) &&
                    std::isfinite(o.passive_pitch_rad[0]) && std::isfinite(o.passive_pitch_rad[1]);
  if (!good) {
    failure_ = "non-finite force or passive pitch at t = " + std::to_string(t_) + " s (step " +
               std::to_string(k_) + ")";
    return false;
  }
  const auto S = static_cast<long long>(opt_.steps_per_cycle);
  cycle_steps_[static_cast<std::size_t>((k_ - 1) % S)] = o;
  return true;
}

ChordwiseCycle ChordwiseBladeElement::run_cycle() {
  ChordwiseCycle c;
  const int S = opt_.steps_per_cycle;
  for (int i = 0; i < S; ++i)
    if (!step())
      return c;
  c.cycle = cycles_done_++;
  Real lo = std::numeric_limits<Real>::infinity(), hi = -lo, sum = 0;
  c.change_rad = have_prev_cycle_ ? 0 : std::numeric_limits<Real>::infinity();
  for (std::size_t k = 0; k < cycle_steps_.size(); ++k) {
    const ChordwiseStep &o = cycle_steps_[k];
    c.mean_force_N += o.f_aero_total_N;
    c.mean_aero_power_W += o.p_aero_W;
    lo = std::min(lo, o.passive_pitch_rad[0]);
    hi = std::max(hi, o.passive_pitch_rad[0]);
    sum += o.passive_pitch_rad[0];
    for (std::size_t i = 0; i < 2; ++i) {
      c.max_te_deflection_over_chord =
          std::max(c.max_te_deflection_over_chord, std::abs(o.te_deflection_over_chord[i]));
      if (have_prev_cycle_)
        c.change_rad =
            std::max(c.change_rad, std::abs(o.passive_pitch_rad[i] - prev_cycle_delta_[i][k]));
      prev_cycle_delta_[i][k] = o.passive_pitch_rad[i];
    }
  }
  have_prev_cycle_ = true;
  c.mean_force_N /= S;
  c.mean_aero_power_W /= S;
  c.passive_pitch_amplitude_rad = 0.5 * (hi - lo);
  c.passive_pitch_mean_rad = sum / S;
  return c;
}

ChordwiseRun ChordwiseBladeElement::run_cycles(int n) {
  ChordwiseRun r;
  r.cycles.reserve(static_cast<std::size_t>(std::max(n, 0)));
  for (int i = 0; i < n; ++i) {
    r.cycles.push_back(run_cycle());
    if (!ok())
      break;
  }
  r.ok = ok();
  return r;
}

ChordwiseRun ChordwiseBladeElement::run_until_periodic(int max_cycles, Real tolerance_rad) {
  ChordwiseRun r;
  for (int i = 0; i < max_cycles; ++i) {
    r.cycles.push_back(run_cycle());
    if (!ok())
      break;
    if (r.cycles.back().change_rad < tolerance_rad) {
      r.periodic = true;
      break;
    }
  }
  r.ok = ok();
  return r;
}

} // namespace wb
