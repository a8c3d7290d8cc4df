#include "aero/blade_element.hpp"

#include <cassert>
#include <cmath>

namespace wb {
namespace {
inline Real sgn(Real x) { return static_cast<Real>((x > 0) - (x < 0)); }
} // namespace

BladeElementModel::BladeElementModel(const Wing &wing, AeroOptions options)
    : opt_(std::move(options)), table_(coefficient_table(opt_.coefficients)) {
  const std::size_t n = wing.blades.size();
  r_.reserve(n);
  dr_.reserve(n);
  c_.reserve(n);
  x0_.reserve(n);
  crot_.reserve(n);
  const Real r2 = wing.radius_of_moment(2) * wing.length_m;
  Real best = 1e300;
  for (std::size_t j = 0; j < n; ++j) {
    const Blade &b = wing.blades[j];
    r_.push_back(b.r_m);
    dr_.push_back(b.dr_m);
    c_.push_back(b.chord_m);
    x0_.push_back(b.axis_over_chord);
    crot_.push_back(rotational_coefficient(opt_.rotational, b.axis_over_chord));
    mass_ += b.mass_kg;
    first_moment_mass_ += b.mass_kg * b.r_m;
    mass_com_offset_ += b.mass_kg * b.com_offset_m;
    if (std::abs(b.r_m - r2) < best) {
      best = std::abs(b.r_m - r2);
      rep_blade_ = j;
    }
  }
  com_local_ = wing.centre_of_mass_local_m();
  I_local_ = wing.inertia_hinge_local_kg_m2(); // (chord, span, normal) axes
}

bool loads_finite(const WingLoads &ld) {
  return ld.f_aero.allFinite() && ld.m_aero_hinge.allFinite() && ld.f_inertial.allFinite() &&
         ld.m_inertial_hinge.allFinite() && std::isfinite(ld.p_aero_W) &&
         std::isfinite(ld.p_inertial_W);
}

void rigid_wing_inertia(const WingState &s, Real mass_kg, const Vec3 &com_local_m,
                        const Mat3 &inertia_local_kg_m2, Vec3 &force_N, Vec3 &moment_hinge_Nm) {
  Mat3 E;
  E.col(0) = s.e_c;
  E.col(1) = s.e_s;
  E.col(2) = s.e_n;
  const Vec3 &w = s.omega, &al = s.alpha;
  const Vec3 dcm = E * com_local_m;
  const Vec3 acm = s.hinge_acc + al.cross(dcm) + w.cross(w.cross(dcm));
  const Mat3 I = E * inertia_local_kg_m2 * E.transpose();
  force_N = mass_kg * acm;
  moment_hinge_Nm = I * al + w.cross(I * w) + mass_kg * dcm.cross(s.hinge_acc);
}

void BladeForces::resize(std::size_t blades) {
  for (auto *v : {&trans_n, &rot_n, &added_mass_n, &magnus_n, &aero_n, &aero_c})
    v->assign(blades, 0.0);
}

void BladeElementModel::evaluate(const WingState &s, WingLoads &out, BladeForces *per_blade) {
  assert(!per_blade || per_blade->aero_n.size() == r_.size());
  const Real rho = opt_.air_density_kg_m3;
  const CoefficientTable &table = *table_;
  const Real hand = s.hand;
  const Vec3 &ec = s.e_c, &es = s.e_s, &en = s.e_n, &w = s.omega, &al = s.alpha;

  // velocity of the axis point at span r relative to the air: w(r) = wh + r (omega x e_s)
  const Vec3 wh = s.hinge_vel - s.wind;
  const Vec3 wxs = w.cross(es);
  const Real Ac = wh.dot(ec), An = wh.dot(en), Bc = wxs.dot(ec), Bn = wxs.dot(en);
  // normal acceleration of the point (r, delta): a_n = G0 + r Gs + delta Gc
  const Vec3 wxc = w.cross(ec);
  const Vec3 gs = al.cross(es) + w.cross(wxs);
  const Vec3 gc = al.cross(ec) + w.cross(wxc);
  Real G0 = s.hinge_acc.dot(en), Gs = gs.dot(en), Gc = gc.dot(en);
  using AMF = AeroOptions::AddedMassForm;
  const bool impulse = opt_.added_mass_form == AMF::kImpulse;
  const Vec3 wxn = w.cross(en); // d e_n / dt
  if (opt_.added_mass_form != AMF::kMaterial) {
    // d/dt (w . e_n) = a . e_n + w . (omega x e_n): add the frame-rotation part
    G0 += wh.dot(wxn);
    Gs += wxs.dot(wxn);
    Gc += wxc.dot(wxn);
  }
  // impulse form: the in-plane part -m_a v_n (omega x e_n), chordwise and spanwise
  const Real Kc = wxn.dot(ec), Ks = wxn.dot(es);
  const Real am_x = impulse ? 0.5 : 0.75; // chord fraction of the added-mass point
  const Real omega_p = hand * w.dot(es);  // pitch rate, d(signed AoA)/dt from rotation [rad/s]
  const Real Cn = wxc.dot(en);            // normal velocity per unit chordwise offset [1/s]
  const bool q34 = opt_.three_quarter_chord_stream;
  const bool cop_ww = opt_.center_of_pressure == AeroOptions::CenterOfPressure::kWhitneyWood2010;

  const bool tr = opt_.translational, am = opt_.added_mass, mg = opt_.magnus;
  const bool rot = opt_.rotational != RotationalModel::kOff;
  const Real am_k = opt_.added_mass_coefficient * rho * kPi / 4;
  const Real mg_k = rho * kPi / 4;

  // sums over blades: forces in (c, n) per component; moments as r*F and delta*F
  Real tc = 0, tn = 0, rn = 0, an = 0, ac = 0, as = 0, mc = 0, mn = 0;
  Real m_rc = 0, m_rn = 0, m_dn = 0, m_ds = 0;
  const std::size_t nb = r_.size();
  for (std::size_t j = 0; j < nb; ++j) {
    const Real r = r_[j], c = c_[j], dr = dr_[j], x0 = x0_[j];
    // local stream at the axis or at the three-quarter chord (chordwise offset d34 < 0)
    const Real wc = Ac + r * Bc, wn = An + r * Bn + (q34 ? (x0 - 0.75) * c * Cn : 0.0);
    const Real U2 = wc * wc + wn * wn;
    const Real U = std::sqrt(U2);
    const Real sc = sgn(wc), sn = sgn(wn);
    Real fc_tr = 0, fn_tr = 0, fn_rot = 0, fn_am = 0, fc_am = 0, fs_am = 0, fc_mg = 0, fn_mg = 0;
    Real x_cp = 0.25; // centre of pressure of the translational force, behind the LE / chord
    if (tr && U > 0) {
      if (cop_ww) // Whitney & Wood 2010 eq. 2.6, alpha in [0, pi/2]
        x_cp = 0.82 * std::atan2(std::abs(wn), std::abs(wc)) / kPi + 0.05;
      const Real awn = std::abs(wn);
      Real CL, CD;
      table.eval(awn / (awn + std::abs(wc)), CL, CD); // = C(atan2(|w_n|, |w_c|))
      const Real q = 0.5 * rho * U * c * dr;          // times (w_c, w_n) gives 1/2 rho U^2 c dr
      const Real sl = sc * sn;                        // lift side (see header)
      fc_tr = q * (CL * sl * wn - CD * wc);
      fn_tr = q * (-CL * sl * wc - CD * wn);
    }
    if (rot)
      fn_rot = crot_[j] * rho * U * omega_p * c * c * dr * sc;
    const Real dmid = (x0 - 0.5) * c, dqc = (x0 - x_cp) * c;
    if (am) {
      const Real d = (x0 - am_x) * c; // chordwise offset of the added-mass point
      const Real a_n = G0 + r * Gs + d * Gc;
      const Real m = am_k * c * c * dr;
      fn_am = -m * a_n;
      if (impulse) {
        const Real v_n = An + r * Bn + d * Cn; // mid-chord normal velocity
        fc_am = -m * v_n * Kc;
        fs_am = -m * v_n * Ks;
      }
    }
    if (mg) {
      const Real qrate = omega_p * sc * (-sn);
      const Real f = mg_k * c * c * dr * qrate * sc * sn; // times (w_n, -w_c) = U e_L
      fc_mg = f * wn;
      fn_mg = -f * wc;
    }
    if (per_blade) {
      per_blade->trans_n[j] = fn_tr;
      per_blade->rot_n[j] = fn_rot;
      per_blade->added_mass_n[j] = fn_am;
      per_blade->magnus_n[j] = fn_mg;
      per_blade->aero_n[j] = fn_tr + fn_rot + fn_am + fn_mg;
      per_blade->aero_c[j] = fc_tr + fc_am + fc_mg;
    }
    tc += fc_tr;
    tn += fn_tr;
    rn += fn_rot;
    an += fn_am;
    ac += fc_am;
    as += fs_am;
    mc += fc_mg;
    mn += fn_mg;
    const Real fc_all = fc_tr + fc_mg + fc_am;
    const Real fn_qc = fn_tr + fn_mg, fn_mid = fn_rot + fn_am;
    m_rc += r * fc_all;
    m_rn += r * (fn_qc + fn_mid);
    m_dn += dqc * fn_qc + dmid * fn_mid;
    m_ds += dmid * fs_am;
  }
  out.f_trans = tc * ec + tn * en;
  out.f_rot = rn * en;
  out.f_added_mass = an * en + ac * ec + as * es;
  out.f_magnus = mc * ec + mn * en;
  out.f_aero = out.f_trans + out.f_rot + out.f_added_mass + out.f_magnus;
  // M = sum (r e_s + delta e_c) x (F_c e_c + F_n e_n + F_s e_s)
  //   = hand [ (sum r F_c - sum delta F_s) e_n - (sum r F_n) e_c + (sum delta F_n) e_s ]
  out.m_aero_hinge = hand * ((m_rc - m_ds) * en - m_rn * ec + m_dn * es);
  out.p_aero_W = -out.m_aero_hinge.dot(s.omega_flap);

  if (!r_.empty()) {
    // representative angle of attack at r2
    const Real r = r_[rep_blade_];
    out.aoa_rep_rad = std::atan2(std::abs(An + r * Bn), std::abs(Ac + r * Bc));
  }

  if (opt_.inertia && mass_ > 0) {
    rigid_wing_inertia(s, mass_, com_local_, I_local_, out.f_inertial, out.m_inertial_hinge);
    out.p_inertial_W = out.m_inertial_hinge.dot(s.omega_flap);
    // stroke tangent: perpendicular to the span within the stroke plane, forward positive
    const Vec3 zs = s.R_GS.col(2);
    Vec3 et = hand * zs.cross(es);
    const Real n = et.norm();
    if (n > 0)
      et /= n;
    out.f_inertial_stroke_N = out.f_inertial.dot(et);
    out.f_ih_A2_N = first_moment_mass_ * s.phi.d2;
    out.f_ih_A3_N = out.f_ih_A2_N + mass_com_offset_ * s.eta.d2 * std::sin(s.eta.v);
    out.f_iv_A4_N = mass_com_offset_ * s.eta.d2 * std::cos(s.eta.v);
  } else {
    out.f_inertial.setZero();
    out.m_inertial_hinge.setZero();
    out.p_inertial_W = 0;
  }
}

} // namespace wb
