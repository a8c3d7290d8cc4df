#pragma once
// Incompressible Navier-Stokes on a periodic uniform Cartesian grid with immersed moving
// bodies by volume penalization, in 2D and 3D (docs/CFD.md has the method, references and
// error behaviour):
//
//   du/dt + div(u u) = -grad(p) / rho + nu lap(u) - chi/eta (u - u_s) - chi_sp/eta_sp (u - U_inf)
//   div(u) = 0
//
// (Angot, Bruneau & Fabrie 1999, Numer. Math. 81:497; Kolomenskiy & Schneider 2009,
// J. Comput. Phys. 228:5687; Engels et al. 2016, FLUSI, Comput. Phys. Commun. 202:1).
// chi in [0, 1] is the bodies' mask, smoothed over +-eps about the surface (d = signed
// distance): chi = 1/2 (1 - sin(pi d / (2 eps))) for |d| < eps; u_s the solid velocity; eta
// [s] the permeability time; chi_sp the sponge layer along every domain edge, where the flow
// relaxes to the far-field velocity U_inf(t) over eta_sp [s]. With vorticity_sponge (2D) the
// sponge term is instead -chi_sp/eta_sp omega in the vorticity equation, applied once per step
// after the stages, and the domain-mean velocity is held at U_inf(t).
//
// Space: staggered (MAC) second-order central differences; advection in divergence form,
// which conserves momentum exactly and kinetic energy for divergence-free u.
// Time: three-stage SSP Runge-Kutta (Shu & Osher 1988, J. Comput. Phys. 77:439); in each
// Euler sub-step the penalization and the velocity sponge are integrated implicitly (no time
// step limit from eta), then the velocity is projected (exact discrete projection with the FFT
// Poisson solver, cfd/poisson_fft.hpp). Time step: CFL on the advective speed and the
// explicit viscous limit (suggest_dt()).
//
// Forces on each body are the reaction to the penalization forcing, summed over the RK
// stages with their weights (1/6, 1/6, 2/3), plus the rate of change of the momentum of the
// fluid inside the body's mask, rho d/dt int(chi u) (which a moving body has to accelerate and
// the real body would not, and which holds what the projection leaves inside). This is the force
// the discrete momentum balance implies exactly; control_volume_force() measures the same force
// from the flow around the body instead.
//
// step() never throws and allocates nothing once the bodies' mask lists have reached their
// size (the first step for rigid bodies); it reports divergence or NaN as a status.
#include "cfd/bodies.hpp"
#include "cfd/grid.hpp"
#include "cfd/poisson_fft.hpp"

#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace wb::cfd {

template <int dim> struct FlowConfig {
  IndexD<dim> cells{};                    // grid cells per direction
  Real h_m = 0;                           // cell edge [m]
  VecD<dim> origin_m = VecD<dim>::Zero(); // lower corner of the domain [m]
  Real density_kg_m3 = 1;                 // fluid density [kg/m^3]
  Real viscosity_m2_s = 0;                // kinematic viscosity nu [m^2/s]
  // far-field velocity imposed in the sponge layer [m/s]; empty: still air (zero)
  std::function<VecD<dim>(Real t)> far_field;
  Real sponge_width_m = 0; // width of the layer along every domain edge [m]; 0: none
  // relaxation time eta_sp there [s]; 0: 0.1 w / U with U the larger of the reference and the
  // far-field speed, or 0.01 w^2 / nu when both are zero
  Real sponge_time_s = 0;
  // what the sponge relaxes. false (velocity): u towards U_inf, implicitly in every stage,
  // then projected. true (vorticity, 2D only; Engels et al. 2016, FLUSI): once per step
  // the vorticity decays as omega <- omega exp(-chi_sp dt / eta_sp), by subtracting the
  // velocity of the removed vorticity (a streamfunction from one more Poisson solve), and the
  // domain-mean velocity is set to U_inf. It leaves irrotational flow alone: a body's own
  // potential far field, which a velocity sponge holds at U_inf. A time-varying U_inf(t)
  // then accelerates the flow by a uniform shift, not by a pressure gradient, so bodies feel
  // no rho V dU/dt from it (docs/CFD.md "Vorticity sponge")
  bool vorticity_sponge = false;
  // penalization permeability time eta [s]; 0: min(0.01 h^2 / nu, 0.01 h / reference speed),
  // a penalization boundary layer sqrt(nu eta) of h / 10 at most (below the grid's error)
  Real penalty_time_s = 0;
  Real mask_half_width_cells = 1; // smoothing half-width eps of the mask over h [-]
  // where the smoothing band sits: chi = S(d + offset eps), S the band about 0; 1 puts the
  // whole band inside the body, 0 centres it on the surface. 0.4 is where the steady Re = 40
  // cylinder's drag stops changing with the grid (C_D the same to 0.1 % at 16, 24 and 32
  // cells per D: its first-order change with h vanishes), calibrated by
  // bench/cfd_cylinder/mask_offset.sh, not on the Re = 100 validation (docs/CFD.md "Mask")
  Real mask_offset = 0.4;
  // pressure-increment projection (the default): every stage applies the last stage's
  // pressure gradient before the penalization and the sponge, and the projection solves for
  // the increment only. The plain projection (false) leaves -dt grad p inside the mask after
  // each stage, a slip at the boundary of first order in dt: on the Re = 100 cylinder at 16
  // cells per D its mean C_D is 1.319, 1.297 and 1.285 at CFL 0.5, 0.25 and 0.125, and the
  // steady Re = 40 one 1.5694, 1.5608 and 1.5561; the increment gives 1.5508 at both CFL 0.5
  // and 0.25 (docs/CFD.md "Time splitting at the body"). The two differ only through the
  // penalization and the sponge (the projection removes any gradient), so without a mask and
  // a sponge they agree to round-off; with them the difference spreads through the flow.
  bool incremental_pressure = true;
  Real cfl = 0.5;            // target dt (sum_a max |u_a|) / h [-]
  Real viscous_number = 0.5; // target dt nu 2 dim / h^2 [-] (explicit limit about 1.25)
  Real dt_max_s = std::numeric_limits<Real>::infinity();
  // speed below which the time step is not lengthened further [m/s] (a run starting at rest)
  Real reference_speed_m_s = 0;
  int threads = 1;
};

// loads on one body in the last step, in the grid frame; per unit span in 2D
template <int dim> struct BodyLoads {
  VecD<dim> force = VecD<dim>::Zero();          // fluid on body [N/m in 2D, N in 3D]
  VecD<dim> pressure_force = VecD<dim>::Zero(); // its pressure part, int p grad(chi) [same]
  VecD<dim> viscous_force = VecD<dim>::Zero();  // the rest (shear and the mask's smoothing)
  Vec3 moment = Vec3::Zero(); // about the body's reference point [N m/m in 2D: z only]
  Real power_W = 0;           // power the body delivers to the fluid [W/m in 2D, W in 3D]
};

struct FlowDiagnostics {
  Real time_s = 0;
  Real dt_s = 0;
  Real cfl = 0;                // dt sum_a max|u_a| / h [-]
  Real max_divergence_1_s = 0; // max |div u| after the step [1/s]
  Real max_speed_m_s = 0;      // max over faces of |u_a| [m/s]
  Real kinetic_energy_J = 0;   // 1/2 rho int |u|^2 [J/m in 2D]
  long steps = 0;
};

// kInvalidStep: dt not positive and finite (nothing was done)
enum class StepStatus { kOk, kNonFinite, kDiverged, kInvalidStep };

template <int dim> class FlowSolver {
public:
  explicit FlowSolver(FlowConfig<dim> config);
  ~FlowSolver();
  FlowSolver(const FlowSolver &) = delete;
  FlowSolver &operator=(const FlowSolver &) = delete;

  // adds a body the caller keeps alive; moving: its mask is rebuilt every stage
  void add_body(Body<dim> *body, bool moving);
  // sets u(x) [m/s] at time t [s] and projects it onto divergence-free fields
  void set_velocity(const std::function<VecD<dim>(const VecD<dim> &)> &u, Real t = 0);

  // adds a uniform velocity du [m/s] to the whole flow (a Galilean change of frame: the flow
  // as seen from a body that changed its speed by -du at once); masks are left as they are
  void add_uniform_velocity(const VecD<dim> &du);
  // time step from the CFL target, the viscous limit and dt_max [s]
  Real suggest_dt() const;
  // advances by dt [s]; on kNonFinite or kDiverged the fields are those of the failed step
  StepStatus step(Real dt);

  Real time() const { return time_; }
  const Grid<dim> &grid() const { return grid_; }
  const FlowConfig<dim> &config() const { return cfg_; }
  const FlowDiagnostics &diagnostics() const { return diag_; }
  std::size_t body_count() const { return bodies_.size(); }
  const BodyLoads<dim> &loads(std::size_t body) const { return loads_[body]; }
  Real penalty_time() const { return eta_; }
  // the thinnest body whose mask reaches chi = 1 on its mid-line, 2 (1 + offset) eps [m]
  // (3 h by default, 4 h at offset 1): thinner plates and chords are partly porous
  // (docs/CFD.md "Mask")
  Real min_solid_thickness() const { return 2 * (1 + cfg_.mask_offset) * eps_; }
  Real sponge_time() const { return eta_sponge_; }

  // padded fields: velocity component a at faces [m/s], kinematic pressure p / rho at centres
  // [m^2/s^2] (the stage-weighted pressure of the last step), mask at faces of component a [-]
  const Field &velocity(int a) const { return u_[static_cast<std::size_t>(a)]; }
  const Field &pressure() const { return p_mean_; }
  const Field &mask(int a) const { return chi_[static_cast<std::size_t>(a)]; }
  const Field &mask_centres() const { return chi_c_; }

  // 2D: vorticity dv/dx - du/dy at the cell corners (x + h, y + h of each cell's origin),
  // n0 x n1 values row-major, into out [1/s]
  void vorticity(std::vector<Real> &out) const;
  // cell-centred velocity component a, n0 x ... values (dimension 0 fastest) [m/s]
  void centred_velocity(int a, std::vector<Real> &out) const;
  // mask at cell centres, n0 x ... values [-]
  void centred_mask(std::vector<Real> &out) const;

  // momentum balance of the fluid in the box [lo, hi] (snapped to cell faces) around a body:
  // the force the fluid inside exerts on whatever it encloses, from the surface fluxes of
  // momentum, pressure and viscous stress at the current fields, minus the change of the
  // box's momentum since the previous call (first call: the flux part only) [N/m in 2D].
  // With the vorticity sponge it also takes out what the sponge moved in the box since the
  // previous call, at the current masks: exact when it is called after every step, as
  // run_flow does
  VecD<dim> control_volume_force(const VecD<dim> &lo, const VecD<dim> &hi);

  // memory the solver will hold for a grid of that size [B]
  static std::size_t estimate_bytes(const IndexD<dim> &cells, int threads = 1,
                                    bool incremental_pressure = true,
                                    bool vorticity_sponge = false);

private:
  struct PenaltyFace {
    std::ptrdiff_t index;
    Real chi;
    Real us;
    int body;
  };

public:
  // The flow's whole state at a step's end (fields, masks, force book-keeping, time and
  // diagnostics), for sub-iterations of a coupled structure: save() copies it, restore() puts
  // it back (the bodies' own state is the caller's). Neither allocates once a checkpoint has
  // held a state of that size.
  struct Checkpoint {
    std::array<Field, dim> u, chi;
    Field p_mean, chi_c, p_last;
    std::array<std::vector<PenaltyFace>, dim> pen;
    std::vector<std::ptrdiff_t> centres;
    std::vector<BodyLoads<dim>> loads, carry, carry_prev;
    bool carry_started = false;
    Real time = 0, body_speed = 0;
    FlowDiagnostics diag;
    VecD<dim> cv_momentum = VecD<dim>::Zero(), cv_shift = VecD<dim>::Zero();
    Field cv_psi;
    Real cv_time = -1;
  };
  void save(Checkpoint &cp) const;
  void restore(const Checkpoint &cp);

private:
  void build_masks(Real t, bool all);
  void build_sponge();
  void penalize(Real dt, Real t, Real weight); // implicit penalty and sponge on w
  // w -= dt grad p with lap p = div w / dt, then u = a0 u0 + (1 - a0) w; p_mean += weight p
  // (with incremental_pressure, p is the increment over p_last_, and p_last_ and p_mean take
  // the sum)
  void project_combine(Real dt, Real weight, Real a0);
  void apply_last_pressure(Real dt); // w -= dt grad p_last_ (incremental_pressure)
  // vorticity_sponge: omega <- omega exp(-chi_sp dt / eta_sp) in u, then mean(u) = U_inf(t)
  void damp_vorticity(Real dt, Real t);
  // the fluid at mask face e moved by du [m/s] along a without the body: its momentum at the
  // last step's end moves too, so the next step books no load for it
  void move_inside_momentum(const PenaltyFace &e, int a, Real du);
  void measure(Real dt); // diagnostics
  Real chi_of(Real d) const;

  FlowConfig<dim> cfg_;
  Grid<dim> grid_;
  std::unique_ptr<PoissonFft<dim>> poisson_;
  std::array<Field, dim> u_, u0_, w_, chi_;
  Field p_mean_, chi_c_;
  // the last stage's pressure, rows of n0 without ghosts as the Poisson solver's (periodic);
  // empty without incremental_pressure
  Field p_last_;
  std::vector<Body<dim> *> bodies_;
  std::vector<bool> moving_;
  std::vector<bool> sampling_; // bodies that take their distributed load (Body::samples_loads)
  std::array<std::vector<PenaltyFace>, dim> pen_;
  // sponge profiles per component and dimension; x cells at each end that can be in it
  std::array<std::array<std::vector<Real>, dim>, dim> sponge_;
  int sponge_x_ends_ = 0;
  std::vector<std::ptrdiff_t> centres_; // cells with chi_c > 0
  std::vector<BodyLoads<dim>> loads_, stage_loads_;
  // momentum, angular momentum and kinetic energy of the fluid inside each body's mask at the
  // end of the step and the one before [N s/m, N m s/m, J/m in 2D] (BodyLoads as a container)
  std::vector<BodyLoads<dim>> carry_, carry_prev_;
  bool carry_started_ = false;
  Real eta_ = 0, eta_sponge_ = 0, eps_ = 0;
  Real time_ = 0;
  Real body_speed_ = 0; // max |u_s| over the masks [m/s]
  FlowDiagnostics diag_;
  // control volume state
  VecD<dim> cv_momentum_ = VecD<dim>::Zero();
  Real cv_time_ = -1;
  // the vorticity sponge's changes of the flow since the last control-volume call: the sum of
  // its uniform shifts of the mean flow [m/s] and of its streamfunctions (n0 x n1 at the cell
  // corners, 2D; empty without the vorticity sponge) [m^2/s]. They move the box's fluid
  // without any flux through its surface, and the balance takes them out
  VecD<dim> cv_shift_ = VecD<dim>::Zero();
  Field cv_psi_;
};

extern template class FlowSolver<2>;
extern template class FlowSolver<3>;

} // namespace wb::cfd
