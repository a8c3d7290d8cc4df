#pragma once
// Spanwise bending of a flapping wing as a cantilever clamped at the hinge, loaded by the
// normal (out-of-plane) forces of its blades: bending moments, deflection, elastic potential
// energy, strain energy density and the deformation power they imply.
// Source: seed 002 (blowfly Calliphora vicina: elastic deformation and energy loss of flapping
// fly wings), eqs. 1-3 and Appendix A9-A14; docs/BENDING.md has the derivations and the
// readings the paper leaves open.
//
// Beam: the wing's blades j (centre r_j, width w_j = dr_j, chord c_j, thickness h_j), root to
// tip; each blade's normal load F_j [N] is spread uniformly over its width (line load F_j / w_j).
// Positive loads, moments and deflections point to the dorsal side (seed 002 after eq. A8).
//
//   local flexural stiffness  EI(r) = 33.0 nN m^2 / (1 + exp(1.70 (r_mm - 4.10)))
//                                                  // seed 002 Fig. 4I (logistic fit)
//   combined stiffness        EI(0->r) = k r^3 / 3 // seed 002 eq. A9 (k spring constant at r)
//   bending moment            M(r) = int_r^R F_n(r'') (r'' - r) dr''          // seed 002 eq. A12
//   blade deflection          delta_j = F r^3 / (3 EI), applied to blade j as a cantilever of
//                             length w_j with the end load F = M_j / w_j that carries the local
//                             moment M_j (the moment at its proximal edge):
//                             delta_j = M_j w_j^2 / (3 EI_j)                  // seed 002 eq. A10
//   tip deflection            each blade's bending carried to the tip by its moment arm:
//                             delta_tip = sum_j F_j' w_j^2 (3 L_j - w_j) / (6 EI_j),
//                             F_j' = M_j / w_j, L_j = R - (r_j - w_j/2)       // seed 002 eq. A11
//   or, exact for the piecewise-uniform load on a variable-EI beam, curvature integrated twice:
//                             theta(x) = int_0^x M/EI, delta(x) = int_0^x theta  (MomentAreaBeam)
//   elastic potential energy  EPE_j = 1.5 EI_j delta_j^2 w_j^-3                // seed 002 eq. 2
//                             (= F' delta_j / 2 of blade j's cantilever; w the blade width)
//   strain energy density     SED_j = 0.5 M_j^2 / (EI_j c_j h_j)              // seed 002 eq. 3
//   elastic efficiency        eps = E_unloading / E_loading                    // seed 002 eq. 1
//   deformation power         P_def = eps <EPE> f   (seed 002 Discussion: 0.8 x 228 nJ x 150 Hz
//                             = 27.3 uW); the unrecovered part (1 - eps) <EPE> f (6.83 uW)
//   inertial, aero power      P = int F_h(r) phi' r dr = sum_j F_h,j v_j      // seed 002 A13, A14
//
// Kernels are pure and never throw or allocate (except the constructors and factories);
// invalid input is reported as a list of problems by the check functions.
#include "core/error.hpp"
#include "core/types.hpp"
#include "model/wing.hpp"
#include <functional>
#include <span>
#include <vector>

namespace wb {

// Local spanwise flexural stiffness EI(r) [N m^2] along the wing: a logistic fit, a table
// (r_m, EI_Nm2) interpolated linearly in log EI (the stiffness spans orders of magnitude) and
// held constant outside it, or any function of r [m].
class SpanwiseStiffness {
public:
  // EI(r) = ei_root / (1 + exp(slope (r_mm - midpoint_mm)))
  static SpanwiseStiffness logistic(Real ei_root_Nm2, Real slope_per_mm, Real midpoint_mm);
  // seed 002 Fig. 4I: 33.0 nN m^2, 1.70 per mm, 4.10 mm (Calliphora vicina)
  static SpanwiseStiffness calliphora_seed002() { return logistic(33.0e-9, 1.70, 4.10); }
  static SpanwiseStiffness table(std::vector<Real> r_m, std::vector<Real> ei_Nm2);
  static SpanwiseStiffness function(std::function<Real(Real r_m)> ei_Nm2_of_r_m);

  Real ei_Nm2(Real r_m) const;
  // What is wrong with this stiffness over [0, length_m] (empty when usable): table sizes,
  // order, non-positive or non-finite values; a function is sampled at 257 points.
  std::vector<Problem> problems(Real length_m) const;

private:
  enum class Kind { kLogistic, kTable, kFunction };
  Kind kind_ = Kind::kLogistic;
  Real ei_root_Nm2_ = 0, slope_per_mm_ = 0, midpoint_mm_ = 0;
  std::vector<Real> r_m_, log_ei_;
  std::function<Real(Real)> fn_;
};

// seed 002 Fig. 4H: polynomial fit of the combined stiffness EI(0->r) [N m^2],
// -49.5 + 71.1 r_mm - 7.28 r_mm^2 nN m^2 (R^2 = 0.38; negative below 0.75 mm, peak 124 nN m^2
// at 4.88 mm). Reported for comparison only: no local stiffness below 124 nN m^2 can give it.
Real seed002_combined_ei_Nm2(Real r_m);
// The combined stiffness a point load at r measures on the variable-EI beam, the inverse of
// seed 002 eq. A9 with delta(r) = F int_0^r (r - x)^2 / EI(x) dx:
//   EI(0->r) = r^3 / (3 int_0^r (r - x)^2 / EI(x) dx)   (Simpson, `intervals` even)
Real combined_ei_Nm2(const SpanwiseStiffness &ei, Real r_m, int intervals = 256);

// The wing as a beam: blade geometry, stiffness at the blade centres, thickness, stations.
struct CantileverBlades {
  Real length_m = 0;                      // R [m]
  std::vector<Real> r_m, width_m;         // blade centres and widths [m]
  std::vector<Real> chord_m, thickness_m; // c_j, h_j [m] (eq. 3)
  std::vector<Real> ei_Nm2;               // EI(r_j) [N m^2]
  std::vector<Real> station_m;            // proximal edges r_j - w_j/2, where M_j is taken [m]
  std::size_t size() const { return r_m.size(); }
};

inline constexpr Real kChitinDensity_kg_m3 = 1200; // seed 002 Methods (Ellington 1984a)

// Blade thickness from mass and area, h_j = m_j / (rho c_j w_j): seed 002 Methods (its table
// 42.8 ... 3.00 um for the blowfly follows from the blade masses and areas with 1200 kg/m^3).
std::vector<Real> blade_thickness_from_mass_m(const Wing &wing,
                                              Real density_kg_m3 = kChitinDensity_kg_m3);
// Builds the beam from a wing; thickness_m empty -> blade_thickness_from_mass_m(wing).
CantileverBlades make_cantilever(const Wing &wing, const SpanwiseStiffness &ei,
                                 std::span<const Real> thickness_m = {});
// Problems of a beam (empty when usable): at least one blade, centres strictly increasing,
// edges non-decreasing, blades inside [0, R], positive widths, chords, thicknesses and EI.
std::vector<Problem> cantilever_problems(const CantileverBlades &b);

// --- seed 002 eq. A12: bending moment --------------------------------------------------------
// M(r) [N m] of piecewise-uniform blade loads f_n_N (line load f_j / w_j over each blade).
Real bending_moment_Nm(std::span<const Real> r_m, std::span<const Real> width_m,
                       std::span<const Real> f_n_N, Real at_m);
// M at many points at once, `at_m` ascending, out.size() == at_m.size(); O(blades + points)
// for blades whose edges are non-decreasing (cantilever_problems checks it).
void bending_moments_Nm(std::span<const Real> r_m, std::span<const Real> width_m,
                        std::span<const Real> f_n_N, std::span<const Real> at_m,
                        std::span<Real> out_Nm);

// --- seed 002 eqs. A10-A11: cantilever deflections ---------------------------------------------
// End deflection of a uniform cantilever of length L under an end load F: F L^3 / (3 EI) (A10)
Real end_load_deflection_m(Real force_N, Real length_m, Real ei_Nm2);
// Deflection at x of a uniform cantilever under a point load F at a (A11 for x >= a):
// F a^2 (3x - a) / (6 EI) for x >= a, F x^2 (3a - x) / (6 EI) for x < a
Real point_load_deflection_m(Real force_N, Real load_at_m, Real at_m, Real ei_Nm2);
// Local deflection of blade j, A10 with the end load M_j / w_j: M_j w_j^2 / (3 EI_j)
Real blade_deflection_m(Real moment_Nm, Real width_m, Real ei_Nm2);
// seed 002 tip deflection (A11 summed over blades) from the moments at the stations [m]
Real tip_deflection_seed002_m(const CantileverBlades &b, std::span<const Real> station_moment_Nm);
// Angle at the hinge between the undeformed span and the line to the deflected tip [deg]
Real tip_deflection_angle_deg(Real tip_deflection_m, Real length_m);

// --- seed 002 eqs. 1-3: energy -----------------------------------------------------------------
Real elastic_potential_energy_J(Real ei_Nm2, Real deflection_m, Real width_m); // eq. 2
Real strain_energy_density_J_m3(Real moment_Nm, Real ei_Nm2, Real chord_m,
                                Real thickness_m);         // eq. 3
Real elastic_efficiency(Real unloading_J, Real loading_J); // eq. 1
// seed 002 Discussion: P_def = eps <EPE> f, and the loss (1 - eps) <EPE> f
Real deformation_power_W(Real mean_epe_J, Real frequency_hz, Real efficiency);
Real elastic_loss_power_W(Real mean_epe_J, Real frequency_hz, Real efficiency);

// --- seed 002 eqs. A13-A14: power of blade forces ------------------------------------------------
// sum_j F_j v_j: with F_j the horizontal force of blade j and v_j = phi' r_j its translational
// speed this is int F_h(r) phi' r dr [W]
Real blade_power_W(std::span<const Real> force_N, std::span<const Real> speed_m_s);

// --- exact beam: curvature integrated twice -----------------------------------------------------
// Euler-Bernoulli cantilever w'' = M(x) / EI(x), w(0) = w'(0) = 0, on a uniform grid of
// `points_per_blade` x blades intervals over [0, R]; M exact for the piecewise-uniform loads,
// theta and delta by cumulative trapezoids (second order). Allocates in the constructor only.
class MomentAreaBeam {
public:
  MomentAreaBeam(const CantileverBlades &b, const SpanwiseStiffness &ei, int points_per_blade);
  struct Result {
    Real tip_deflection_m = 0;
    Real tip_slope_rad = 0;
    Real strain_energy_J = 0; // int M^2 / (2 EI) dx
  };
  // blade_deflection_m, when not empty (size blades), receives delta at the blade centres.
  Result solve(std::span<const Real> f_n_N, std::span<Real> blade_deflection_m = {});
  std::size_t intervals() const { return x_m_.size() - 1; }

private:
  std::vector<Real> r_m_, width_m_, x_m_, inv_ei_, m_, theta_, delta_;
  std::vector<std::size_t> centre_index_;
  std::vector<Real> centre_weight_;
};

// --- time-binned spanwise profiles (seed 002 Figs. 6-7) ------------------------------------------
// Weighted mean of a per-blade quantity within `bins` equal bins of the cycle, tau in [0, 1).
class SpanwiseBins {
public:
  SpanwiseBins(int bins, std::size_t blades);
  static int bin_of(Real tau, int bins); // floor(bins * tau), tau wrapped into [0, 1)
  void add(int bin, std::span<const Real> values, Real weight = 1);
  // means()[b * blades + j]; bins without samples are 0
  std::vector<Real> means() const;
  int bins() const { return bins_; }
  std::size_t blades() const { return blades_; }
  Real weight(int bin) const { return weight_[static_cast<std::size_t>(bin)]; }

private:
  int bins_;
  std::size_t blades_;
  std::vector<Real> sum_, weight_;
};

} // namespace wb
