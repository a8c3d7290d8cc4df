#pragma once
// Quasi-steady blade-element aerodynamics and wing inertia of one rigid flapping wing.
//
// For each blade (strip of width dr at span r, chord c, axis x0 c behind the leading edge),
// with w = v_axis - v_wind the wing's velocity relative to the air, w_c = w.e_c, w_n = w.e_n
// its chordwise and normal parts (spanwise flow ignored, independence principle),
// U = sqrt(w_c^2 + w_n^2) and alpha = atan2(|w_n|, |w_c|):
//   translational   dF = 1/2 rho U^2 c dr (C_L e_L + C_D e_D)        (Dickinson et al. 1999)
//                   with w taken at the axis, or at the three-quarter chord (Walker 2002)
//                   e_D = -w/U in the chord plane, e_L normal to it, towards the side the
//                   air pushes (the pressure side), applied at the quarter chord, or at the
//                   angle-dependent centre of pressure x_cp/c = 0.82 alpha/pi + 0.05 behind
//                   the leading edge (Whitney & Wood 2010, J. Fluid Mech. 660:197, eq. 2.6,
//                   their fit to Dickinson et al. 1999 robotic-wing data)
//   rotational      dF_n = C_rot rho U omega_p c^2 dr sgn(w_c)     (Sane & Dickinson 2002),
//                   normal to the chord at mid chord, omega_p the pitch rate about the span
//   added mass      dF_n = -beta rho pi/4 c^2 dr a_n(3/4 c)       (seed 002 eq. A5, Walker 2002):
//                   a_n the full normal acceleration of the three-quarter-chord point,
//                   including the rotational acceleration terms, applied at mid chord
//   Magnus          dF = rho pi/4 c^2 dr U q e_L                   (seed 002 eq. A1), q the
//                   rate of change of the angle of attack due to rotation (off by default)
// Wing inertia (full rigid body): F_i = m_w a_cm, M_i,hinge = I alpha + omega x I omega +
// m_w d_cm x a_hinge (force and moment the wing root must supply to move the wing's mass);
// seed 002 eqs. A2-A4 components are kept as diagnostics.
// The element loop is scalar: e_c, e_s, e_n, omega are the same for all blades of a rigid
// wing, so sums over blades of (F_c, F_n, r F, delta F) give forces and moments exactly.
#include "aero/coefficients.hpp"
#include "kinematics/wing_motion.hpp"
#include "model/wing.hpp"
#include <memory>
#include <vector>

namespace wb {

struct AeroOptions {
  Real air_density_kg_m3 = kAirDensity_kg_m3;
  TranslationalCoefficients coefficients = TranslationalCoefficients::dickinson1999();
  RotationalModel rotational = RotationalModel::kTheory;
  bool added_mass = true;
  Real added_mass_coefficient = 1.0; // beta of seed 002 eq. A5
  bool magnus = false;               // seed 002 excludes it from lift (Methods)
  bool translational = true;
  bool inertia = true;
  // Point whose velocity sets the local stream (U, alpha) of the translational force:
  // false: the rotational axis (Sane & Dickinson 2002 style, rotation through C_rot);
  // true: the three-quarter-chord point (Walker 2002 USBE, "angle of local stream", used by
  // seed 002; its rotation-induced normal velocity carries the rotational lift, so the
  // separate rotational term is normally off).
  bool three_quarter_chord_stream = false;
  // Added-mass form:
  //  kMaterial   seed 002 eq. A5 (Walker 2002): -m_a (a_3/4 . e_n) e_n, the material normal
  //              acceleration of the three-quarter-chord point (default: the seed's model);
  //  kNormalRate -m_a d(w_3/4 . e_n)/dt e_n, the rate of change of that normal velocity
  //              (a.e_n + w.(omega x e_n); Sane & Dickinson 2001's r phi'' sin a + r phi' a' cos
  //              a);
  //  kImpulse    -d/dt (m_a (w_1/2 . e_n) e_n), the rate of change of the added momentum of
  //              the mid-chord normal velocity (potential flow, Sedov): its cycle mean is zero.
  // The first two are not time derivatives of a periodic quantity (the normal they project
  // on rotates), so their cycle means are not zero: in the blowfly they add about half of the
  // weight, and they carry the axis-position effect seed 002 reports (docs/MODEL.md).
  enum class AddedMassForm { kMaterial, kNormalRate, kImpulse };
  AddedMassForm added_mass_form = AddedMassForm::kMaterial;
  // Where the translational force acts along the chord. The quarter chord gives no pitching
  // moment about a quarter-chord axis, so a passively feathering wing (fsi/feathering_hinge)
  // would feel no aerodynamic restoring moment from translation; the Whitney & Wood 2010
  // centre of pressure moves aft with the angle of attack (0.05 c at 0, 0.46 c at 90 deg).
  enum class CenterOfPressure { kQuarterChord, kWhitneyWood2010 };
  CenterOfPressure center_of_pressure = CenterOfPressure::kQuarterChord;
};

// Loads on one wing at one instant, global frame. Aerodynamic forces are the air's force on
// the wing [N]; moments are about the hinge [N m]; powers are positive when the flight motor
// does work (aero: on the air; inertial: on the wing's mass), in the frame moving with the body.
struct WingLoads {
  Vec3 f_trans, f_rot, f_added_mass, f_magnus; // components [N]
  Vec3 f_aero;                                 // sum of the four [N]
  Vec3 m_aero_hinge;                           // [N m]
  Vec3 f_inertial;                             // m_w a_cm [N]
  Vec3 m_inertial_hinge;                       // [N m]
  Real p_aero_W = 0, p_inertial_W = 0;
  Real f_inertial_stroke_N = 0; // f_inertial along the stroke tangent (seed 002 "horizontal")
  Real f_ih_A2_N = 0;           // seed 002 eq. A2: sum m r phi''
  Real f_ih_A3_N = 0;           // seed 002 eq. A3: A2 + sum m l eta'' sin eta
  Real f_iv_A4_N = 0;           // seed 002 eq. A4: sum m l eta'' cos eta
  Real aoa_rep_rad = 0;         // angle of attack of the blade at r2 (representative) [rad]
};

// Per-blade aerodynamic forces of one evaluation, root to tip, one entry per blade [N]: the
// components normal to the wing (along e_n) and the chordwise ones (along e_c). Seed 002's
// spanwise bending (eqs. A6-A8) needs the normal loads blade by blade.
struct BladeForces {
  std::vector<Real> trans_n, rot_n, added_mass_n, magnus_n; // normal components [N]
  std::vector<Real> aero_n;                                 // their sum [N]
  std::vector<Real> aero_c;                                 // chordwise sum [N]
  void resize(std::size_t blades);
};

// true when every force, moment and power of `ld` is finite
bool loads_finite(const WingLoads &ld);

// Inertial load of a rigid wing about its hinge (the force and moment the root must supply to
// move the wing's mass): F = m a_cm, M = I alpha + omega x I omega + m d_cm x a_hinge, with the
// centre of mass d_cm and inertia I about the hinge given in (e_c, e_s, e_n) axes.
void rigid_wing_inertia(const WingState &s, Real mass_kg, const Vec3 &com_local_m,
                        const Mat3 &inertia_local_kg_m2, Vec3 &force_N, Vec3 &moment_hinge_Nm);

class BladeElementModel {
public:
  BladeElementModel(const Wing &wing, AeroOptions options);
  // No allocation: all per-blade arrays are sized in the constructor. `per_blade`, when
  // given, must be sized to blade_count() (BladeForces::resize) and receives each blade's
  // forces.
  void evaluate(const WingState &s, WingLoads &out, BladeForces *per_blade = nullptr);
  const AeroOptions &options() const { return opt_; }
  std::size_t blade_count() const { return r_.size(); }

private:
  AeroOptions opt_;
  std::shared_ptr<const CoefficientTable> table_; // C_L, C_D without trigonometry in the loop
  // structure of arrays, one entry per blade
  std::vector<Real> r_, dr_, c_, x0_, crot_;
  std::size_t rep_blade_ = 0;
  Real mass_ = 0, first_moment_mass_ = 0, mass_com_offset_ = 0;
  Vec3 com_local_; // centre of mass in (e_c, e_s, e_n) coordinates
  Mat3 I_local_;   // inertia about the hinge in (e_c, e_s, e_n) coordinates
};

} // namespace wb
