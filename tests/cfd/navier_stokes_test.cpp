// The 2D Navier-Stokes solver (engine/cfd): exact projection, Taylor-Green decay and its
// observed order of accuracy, momentum and energy budgets, immersed bodies (both force
// measurements agree), the no-allocation step, and failure as a status (docs/CFD.md).
// The per-step allocation count replaces the global operator new / delete for test_cfd
// (tests/support/alloc_counter.hpp: this is the one file of the executable that includes it).
#include "cfd/navier_stokes.hpp"

#include "support/alloc_counter.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

namespace {

using namespace wb;
using namespace wb::cfd;

FlowConfig<2> periodic_box(int n, Real nu) {
  FlowConfig<2> c;
  c.cells = {n, n};
  c.h_m = 2 * kPi / n;
  c.viscosity_m2_s = nu;
  return c;
}

// 2D Taylor-Green vortex u = sin x cos y F(t), v = -cos x sin y F(t), F = exp(-2 nu t)
// (VALIDATION.md "CFD"; an exact Navier-Stokes solution on [0, 2 pi]^2)
VecD<2> taylor_green(const VecD<2> &x) {
  return VecD<2>(std::sin(x[0]) * std::cos(x[1]), -std::cos(x[0]) * std::sin(x[1]));
}

// relative L2 error of the velocity against Taylor-Green at the solver's time
Real taylor_green_error(const FlowSolver<2> &s, Real nu) {
  const Real F = std::exp(-2 * nu * s.time());
  Real e2 = 0, r2 = 0;
  const auto &g = s.grid();
  for (int a = 0; a < 2; ++a)
    for (int j = 0; j < g.n(1); ++j)
      for (int i = 0; i < g.n(0); ++i) {
        const Real exact = F * taylor_green(g.face({i, j}, a))[a];
        const Real v = s.velocity(a)[static_cast<std::size_t>(g.index({i, j}))];
        e2 += (v - exact) * (v - exact);
        r2 += exact * exact;
      }
  return std::sqrt(e2 / r2);
}

void run_to(FlowSolver<2> &s, Real t_end) {
  while (s.time() < t_end - 1e-12) {
    ASSERT_EQ(s.step(std::min(s.suggest_dt(), t_end - s.time())), StepStatus::kOk)
        << "t = " << s.time();
  }
}

// worst |lap(phi) - rhs| of PoissonFft on a grid of the given size and thread count, for a
// random zero-mean rhs: the transforms are blocks of 1D plans shared by the threads, so odd
// sizes, partial blocks, several threads and 3D each take other code paths
template <int dim> Real poisson_residual(const IndexD<dim> &n, int threads) {
  const Real h = 0.1;
  const Grid<dim> g(n, h, VecD<dim>::Zero());
  PoissonFft<dim> poisson(g, threads);
  std::mt19937 rng(7);
  std::uniform_real_distribution<Real> U(-1, 1);
  std::vector<Real> rhs(static_cast<std::size_t>(g.cells()));
  Real mean = 0;
  for (auto &r : rhs)
    mean += (r = U(rng));
  mean /= static_cast<Real>(rhs.size());
  for (auto &r : rhs)
    r -= mean;
  std::copy(rhs.begin(), rhs.end(), poisson.rhs());
  Field phi(static_cast<std::size_t>(g.padded_size()));
  poisson.solve_into(phi.data());
  Real worst = 0, phi_sum = 0;
  for (std::ptrdiff_t r = 0; r < g.rows(); ++r) {
    const std::ptrdiff_t p0 = g.row_start(r);
    for (std::ptrdiff_t i = 0; i < g.n(0); ++i) {
      const std::ptrdiff_t p = p0 + i;
      Real lap = -2 * dim * phi[static_cast<std::size_t>(p)];
      for (int d = 0; d < dim; ++d)
        lap += phi[static_cast<std::size_t>(p + g.stride(d))] +
               phi[static_cast<std::size_t>(p - g.stride(d))];
      lap /= h * h;
      worst = std::max(worst, std::abs(lap - rhs[static_cast<std::size_t>(r * g.n(0) + i)]));
      phi_sum += phi[static_cast<std::size_t>(p)];
    }
  }
  EXPECT_NEAR(phi_sum / static_cast<Real>(g.cells()), 0.0, 1e-12) << "phi has zero mean";
  return worst;
}

TEST(Poisson, InvertsTheDiscreteLaplacianExactly) {
  EXPECT_LT(poisson_residual<2>({24, 16}, 1), 1e-10);
}

TEST(Poisson, OddSizesPartialBlocksAndThreadsGiveTheSameExactInverse) {
  for (int threads : {1, 2, 3}) {
    // 25 x 15: odd rows (misaligned row starts), one partial group and one partial block
    EXPECT_LT(poisson_residual<2>({25, 15}, threads), 1e-10) << threads << " threads";
    // 27 x 16: FFTW has no unbuffered real-to-complex plan for 27; planned with buffers
    EXPECT_LT(poisson_residual<2>({27, 16}, threads), 1e-10) << threads << " threads";
    // 64 x 40 (33 spectral columns: 3 blocks, the last of 1; 40 rows: groups of 16, 16, 8)
    EXPECT_LT(poisson_residual<2>({64, 40}, threads), 1e-9) << threads << " threads";
    // 62 x 70: 32 spectral columns (two full blocks), 70 rows: 5 groups, the last of 6, so
    // with 2 threads each has groups and a block of its own
    EXPECT_LT(poisson_residual<2>({62, 70}, threads), 1e-9) << threads << " threads";
  }
}

TEST(Poisson, ThreeDimensionsInvertTheSevenPointLaplacian) {
  for (int threads : {1, 2, 3}) {
    EXPECT_LT(poisson_residual<3>({12, 10, 9}, threads), 1e-10) << threads << " threads";
    // odd n0 (buffered plans), slabs of 45 x 12 (groups of 16 ... 4 planes of 10)
    EXPECT_LT(poisson_residual<3>({45, 12, 20}, threads), 1e-10) << threads << " threads";
    // an odd group size with odd slab length: plans per alignment of the group's start
    EXPECT_LT(poisson_residual<3>({25, 79, 20}, threads), 1e-9) << threads << " threads";
  }
}

TEST(Poisson, SolvesAllocateNothingOnMeasuredPlans) {
  // 256^2 is planned with FFTW_MEASURE, where FFTW picked a buffered plan before (1,026
  // allocations per solve at 1024^2): no operator new and no C allocation per solve
  for (int threads : {1, 2}) {
    const Grid<2> g({256, 256}, 0.1, VecD<2>::Zero());
    PoissonFft<2> poisson(g, threads);
    std::fill(poisson.rhs(), poisson.rhs() + g.cells(), 0.0);
    poisson.solve(); // warm-up
    wbtest::AllocationCounter count;
    poisson.solve();
    poisson.solve();
    const long long heap = count.heap_calls();
    EXPECT_EQ(count.stop(), 0) << threads << " threads";
    if (heap >= 0) {
      EXPECT_EQ(heap, 0) << threads << " threads";
    }
  }
}

TEST(Projection, MakesAnyFieldDivergenceFree) {
  FlowSolver<2> s(periodic_box(32, 0.01));
  std::mt19937 rng(3);
  std::uniform_real_distribution<Real> U(-1, 1);
  s.set_velocity([&](const VecD<2> &) { return VecD<2>(U(rng), U(rng)); });
  EXPECT_LT(s.diagnostics().max_divergence_1_s, 1e-11);
  EXPECT_GT(s.diagnostics().kinetic_energy_J, 1.0);
}

TEST(TaylorGreen, SecondOrderInSpaceAndTheL2ErrorAt64) {
  const Real nu = 0.1, T = 1.0;
  std::vector<Real> err;
  for (const int n : {16, 32, 64}) {
    FlowSolver<2> s(periodic_box(n, nu));
    s.set_velocity(taylor_green);
    run_to(s, T);
    err.push_back(taylor_green_error(s, nu));
    EXPECT_LT(s.diagnostics().max_divergence_1_s, 1e-10) << n;
  }
  const Real order1 = std::log2(err[0] / err[1]), order2 = std::log2(err[1] / err[2]);
  RecordProperty("l2_error_64", std::to_string(err[2]));
  EXPECT_NEAR(order1, 2.0, 0.1);
  EXPECT_NEAR(order2, 2.0, 0.1);
  // 64^2 at nu = 0.1, t = 1 (docs/CFD.md): 1.61e-4
  EXPECT_LT(err[2], 2e-4);
  EXPECT_GT(err[2], 1e-5); // a solver that returned the initial field scaled would not be here
}

TEST(TaylorGreen, KineticEnergyDecaysAsExpMinus4NuT) {
  const Real nu = 0.05;
  FlowSolver<2> s(periodic_box(48, nu));
  s.set_velocity(taylor_green);
  const Real e0 = s.diagnostics().kinetic_energy_J;
  run_to(s, 2.0);
  const Real ratio = s.diagnostics().kinetic_energy_J / e0;
  EXPECT_NEAR(ratio / std::exp(-4 * nu * 2.0), 1.0, 2e-3);
  // exact initial energy 1/2 int (u^2 + v^2) = pi^2 on [0, 2 pi]^2 (discrete: to 1e-12)
  EXPECT_NEAR(e0, kPi * kPi, 1e-9);
}

TEST(Periodic, ConservesMomentumAndInviscidEnergyToRoundOff) {
  FlowSolver<2> s(periodic_box(32, 1e-12));
  std::mt19937 rng(11);
  std::uniform_real_distribution<Real> U(-1, 1);
  // a smooth random field: a few Fourier modes
  std::vector<std::array<Real, 4>> modes;
  for (int k = 0; k < 6; ++k)
    modes.push_back({U(rng), U(rng), std::round(3 * U(rng)), std::round(3 * U(rng))});
  s.set_velocity([&](const VecD<2> &x) {
    VecD<2> v(0.3, -0.2);
    for (const auto &m : modes)
      v += VecD<2>(m[0], m[1]) * std::sin(m[2] * x[0] + m[3] * x[1] + m[0]);
    return v;
  });
  auto momentum = [&](int a) {
    Real sum = 0;
    const auto &g = s.grid();
    for (int j = 0; j < g.n(1); ++j)
      for (int i = 0; i < g.n(0); ++i)
        sum += s.velocity(a)[static_cast<std::size_t>(g.index({i, j}))];
    return sum;
  };
  const Real mx = momentum(0), my = momentum(1), e0 = s.diagnostics().kinetic_energy_J;
  for (int k = 0; k < 40; ++k)
    ASSERT_EQ(s.step(0.2 * s.suggest_dt()), StepStatus::kOk);
  EXPECT_NEAR(momentum(0), mx, 1e-10 * std::abs(mx) + 1e-10);
  EXPECT_NEAR(momentum(1), my, 1e-10 * std::abs(my) + 1e-10);
  // the divergence form conserves energy in space; RK3 dissipates O(dt^4) per unit time
  EXPECT_NEAR(s.diagnostics().kinetic_energy_J / e0, 1.0, 1e-4);
}

// a fixed circle of diameter 1 at the origin (the cylinder cases' body)
RigidBody2 fixed_cylinder() {
  Shape2 circle;
  circle.a = 0.5;
  return RigidBody2(circle, fixed_motion(Eigen::Vector2d::Zero()));
}

// a cylinder of diameter 1 in a free stream 1 at Re = 40 (steady wake), D/h = 10
struct Cylinder {
  FlowConfig<2> config(int ppd, Real re) {
    FlowConfig<2> c;
    c.h_m = 1.0 / ppd;
    c.cells = {14 * ppd, 12 * ppd};
    c.origin_m = VecD<2>(-4, -6);
    c.viscosity_m2_s = 1.0 / re;
    c.far_field = [](Real) { return VecD<2>(1, 0); };
    c.sponge_width_m = 1.5;
    c.reference_speed_m_s = 1;
    return c;
  }
};

// the vorticity sponge (FlowConfig::vorticity_sponge) after one step: the same step without a
// sponge, with the vorticity at every cell corner times exp(-chi_sp dt / eta_sp), chi_sp the
// documented ramp at the corner, up to one constant (the removed mean, which no periodic
// streamfunction carries), and the mean velocity the far field's
TEST(VorticitySponge, DampsTheVorticityByExpMinusChiDtOverEtaAndSetsTheMeanFlow) {
  const int n = 64;
  const Real w = 1.2, eta = 0.02;
  FlowConfig<2> c = periodic_box(n, 0.01);
  c.far_field = [](Real) { return VecD<2>(0.5, 0.1); };
  c.sponge_width_m = w;
  c.sponge_time_s = eta;
  c.vorticity_sponge = true;
  FlowConfig<2> plain = c;
  plain.sponge_width_m = 0;
  plain.vorticity_sponge = false;
  FlowSolver<2> a(c), b(plain);
  std::mt19937 rng(5);
  std::uniform_real_distribution<Real> U(-1, 1);
  std::vector<std::array<Real, 4>> modes;
  for (int k = 0; k < 6; ++k)
    modes.push_back({U(rng), U(rng), std::round(1 + 2 * std::abs(U(rng))), std::round(3 * U(rng))});
  const auto field = [&](const VecD<2> &x) {
    VecD<2> v(0.3, -0.2);
    for (const auto &m : modes)
      v += VecD<2>(m[0], m[1]) * std::sin(m[2] * x[0] + m[3] * x[1] + m[0]);
    return v;
  };
  a.set_velocity(field);
  b.set_velocity(field);
  const Real dt = 0.01; // dt / eta = 0.5: a visible decay
  ASSERT_EQ(a.step(dt), StepStatus::kOk);
  ASSERT_EQ(b.step(dt), StepStatus::kOk);
  std::vector<Real> wa, wb;
  a.vorticity(wa);
  b.vorticity(wb);
  const auto &g = a.grid();
  const Real L = g.length(0), h = g.h();
  const auto ramp = [&](Real x) {
    const Real s = std::min(x, L - x);
    return s < w ? 0.5 * (1 + std::cos(kPi * std::max(s, 0.0) / w)) : 0.0;
  };
  Real lo = 1e300, hi = -1e300, peak = 0, damped = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const std::size_t k = static_cast<std::size_t>(j * n + i);
      const Real chi = std::max(ramp((i + 1) * h), ramp((j + 1) * h)); // the corner's
      const Real r = wa[k] - wb[k] * std::exp(-chi * dt / eta);
      lo = std::min(lo, r);
      hi = std::max(hi, r);
      peak = std::max(peak, std::abs(wb[k]));
      if (chi > 0.9)
        damped = std::max(damped, std::abs(wb[k] - wa[k]));
    }
  EXPECT_LT(hi - lo, 1e-10 * peak) << "omega_sponge = omega exp(-chi dt / eta) + const";
  EXPECT_GT(damped, 0.2 * peak) << "the sponge did take vorticity out";
  Real mean_u = 0, mean_v = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      mean_u += a.velocity(0)[static_cast<std::size_t>(g.index({i, j}))];
      mean_v += a.velocity(1)[static_cast<std::size_t>(g.index({i, j}))];
    }
  EXPECT_NEAR(mean_u / (n * n), 0.5, 1e-12);
  EXPECT_NEAR(mean_v / (n * n), 0.1, 1e-12);
  EXPECT_LT(a.diagnostics().max_divergence_1_s, 1e-10);
}

TEST(VorticitySponge, IsRefusedIn3D) {
  FlowConfig<3> c;
  c.cells = {8, 8, 8};
  c.h_m = 0.1;
  c.viscosity_m2_s = 0.01;
  c.sponge_width_m = 0.2;
  c.vorticity_sponge = true;
  EXPECT_THROW(FlowSolver<3>{c}, std::invalid_argument);
}

TEST(CfdPhysics, CylinderPenalizationAndControlVolumeForcesAgreeAtRe40) {
  FlowSolver<2> s(Cylinder{}.config(10, 40));
  RigidBody2 body = fixed_cylinder();
  s.add_body(&body, false);
  Real cd = 0, cd_cv = 0, cl = 0, cd_p = 0;
  int samples = 0;
  while (s.time() < 25) {
    ASSERT_EQ(s.step(s.suggest_dt()), StepStatus::kOk);
    const VecD<2> F = s.control_volume_force(VecD<2>(-1.5, -1.5), VecD<2>(2, 1.5));
    if (s.time() > 20) {
      cd += 2 * s.loads(0).force[0]; // C_D = F / (1/2 rho U^2 D)
      cl += 2 * s.loads(0).force[1];
      cd_cv += 2 * F[0];
      cd_p += 2 * s.loads(0).pressure_force[0];
      ++samples;
    }
  }
  cd /= samples;
  cd_cv /= samples;
  cl /= samples;
  cd_p /= samples;
  RecordProperty("cd", std::to_string(cd));
  RecordProperty("cd_control_volume", std::to_string(cd_cv));
  std::printf("Re 40, D/h 10: C_D %.4f (control volume %.4f), C_L %.2e, C_D pressure %.4f\n", cd,
              cd_cv, cl, cd_p);
  // Re = 40: C_D 1.51-1.62 (Tritton 1959; Dennis & Chang 1970 1.52); a D/h = 10 mask is
  // about 10 % high (docs/CFD.md), so this is a plausibility band, not the validation
  EXPECT_GT(cd, 1.45);
  EXPECT_LT(cd, 1.9);
  EXPECT_NEAR(cd_cv / cd, 1.0, 0.01);
  EXPECT_NEAR(cl, 0.0, 0.01); // steady symmetric wake
  EXPECT_GT(cd_p / cd, 0.5);  // pressure drag is the larger part at Re = 40 (about 2/3)
  EXPECT_LT(cd_p / cd, 0.85);
  // under the adaptive time step the force of the steady wake is smooth from step to step
  const Real before = s.loads(0).force[0];
  ASSERT_EQ(s.step(s.suggest_dt()), StepStatus::kOk);
  EXPECT_NEAR(s.loads(0).force[0] / before, 1.0, 1e-3);
  // the flow inside the body follows it
  EXPECT_LT(std::abs(s.velocity(
                0)[static_cast<std::size_t>(s.grid().index(s.grid().cell_of(VecD<2>(0, 0))))]),
            0.02);
}

// with the vorticity sponge the two force measurements still agree: the balance takes out what
// the sponge moves in the box (the mean-flow shifts and the velocity of the vorticity it
// removes), and the bodies do not book it (without the box's correction the control volume
// is 9 % low here; with it, 0.13 % against the velocity sponge's 0.12 % in the test above)
TEST(CfdPhysics, PenalizationAndControlVolumeForcesAgreeWithTheVorticitySponge) {
  FlowConfig<2> c = Cylinder{}.config(10, 40);
  c.vorticity_sponge = true;
  c.sponge_time_s = 0.05;
  FlowSolver<2> s(c);
  RigidBody2 body = fixed_cylinder();
  s.add_body(&body, false);
  Real cd = 0, cd_cv = 0;
  int samples = 0;
  while (s.time() < 25) {
    ASSERT_EQ(s.step(s.suggest_dt()), StepStatus::kOk);
    const VecD<2> F = s.control_volume_force(VecD<2>(-1.5, -1.5), VecD<2>(2, 1.5));
    if (s.time() > 20) {
      cd += 2 * s.loads(0).force[0];
      cd_cv += 2 * F[0];
      ++samples;
    }
  }
  cd /= samples;
  cd_cv /= samples;
  std::printf("Re 40, D/h 10, vorticity sponge: C_D %.4f (control volume %.4f)\n", cd, cd_cv);
  EXPECT_GT(cd, 1.45);
  EXPECT_LT(cd, 1.9);
  EXPECT_NEAR(cd_cv / cd, 1.0, 3e-3);
}

// The time splitting at the body: the plain projection leaves -dt grad p inside the mask after
// every stage, a slip of first order in dt, so the steady Re = 40 drag depends on the time
// step; the pressure increment (the default) removes it (docs/CFD.md "Time splitting at the
// body"). Mean C_D over 20 < t < 25 at D/h = 10, at CFL 0.5 and 0.25.
TEST(CfdPhysics, PressureIncrementMakesTheSteadyDragIndependentOfTheTimeStep) {
  auto drag = [](bool incremental, Real cfl) {
    FlowConfig<2> c = Cylinder{}.config(10, 40);
    c.incremental_pressure = incremental;
    c.cfl = cfl;
    FlowSolver<2> s(c);
    RigidBody2 body = fixed_cylinder();
    s.add_body(&body, false);
    Real cd = 0;
    int samples = 0;
    while (s.time() < 25) {
      EXPECT_EQ(s.step(s.suggest_dt()), StepStatus::kOk);
      if (s.time() > 20) {
        cd += 2 * s.loads(0).force[0];
        ++samples;
      }
    }
    return cd / samples;
  };
  const Real plain_a = drag(false, 0.5), plain_b = drag(false, 0.25);
  const Real inc_a = drag(true, 0.5), inc_b = drag(true, 0.25);
  std::printf("Re 40, D/h 10, C_D at CFL 0.5 / 0.25: plain %.5f / %.5f, increment %.5f / %.5f\n",
              plain_a, plain_b, inc_a, inc_b);
  // plain: halving dt moves C_D by about half its distance to the increment's value
  EXPECT_GT(std::abs(plain_a - plain_b) / plain_b, 3e-3);
  EXPECT_LT(std::abs(inc_a - inc_b) / inc_b, 3e-4);
  // the increment is where the plain projection goes as dt shrinks: halving dt takes it
  // about half way there (measured 0.57), and first-order Richardson extrapolation lands near
  EXPECT_LT(std::abs(plain_b - inc_b), 0.7 * std::abs(plain_a - inc_b));
  EXPECT_NEAR(inc_b, 2 * plain_b - plain_a, 0.5 * std::abs(plain_a - plain_b));
}

// a checkpoint holds the pressure increment's last pressure: restoring it repeats the steps
// bit for bit, and a checkpoint of the other projection is refused with the solver unchanged
TEST(CfdPhysics, CheckpointRepeatsTheStepsWithThePressureIncrement) {
  FlowConfig<2> c = Cylinder{}.config(8, 100);
  ASSERT_TRUE(c.incremental_pressure); // the default
  FlowSolver<2> s(c);
  RigidBody2 body = fixed_cylinder();
  s.add_body(&body, false);
  const Real dt = s.suggest_dt();
  for (int k = 0; k < 5; ++k)
    ASSERT_EQ(s.step(dt), StepStatus::kOk);
  FlowSolver<2>::Checkpoint cp;
  s.save(cp);
  auto run = [&] {
    for (int k = 0; k < 5; ++k)
      EXPECT_EQ(s.step(dt), StepStatus::kOk);
    return std::make_pair(s.velocity(0), s.loads(0).force[0]);
  };
  const auto first = run();
  s.restore(cp);
  const auto again = run();
  EXPECT_EQ(first.first, again.first);
  EXPECT_EQ(first.second, again.second);
  // the plain projection's checkpoint has no last pressure
  FlowConfig<2> plain_config = c;
  plain_config.incremental_pressure = false;
  FlowSolver<2> plain(plain_config);
  FlowSolver<2>::Checkpoint other;
  plain.save(other);
  EXPECT_THROW(s.restore(other), std::invalid_argument);
  EXPECT_EQ(s.velocity(0), again.first);
}

TEST(MovingBody, ForceOfAnAcceleratingCylinderInStillFluidIsItsAddedMass) {
  // a circle accelerated from rest in still fluid: F = -(m_a + m_f) a at first, where the
  // added mass m_a = rho pi R^2 and the displaced fluid mass rho pi R^2 (the fluid inside is
  // carried with it and removed by the inside-momentum correction). Returns the mean force
  // over 0.05 < t < 0.2 s over -m_a a, at D/h = 2 cells_per_radius
  const Real accel = 1.0;        // [m/s^2], for t < 0.2
  const Real added = kPi * 0.25; // rho pi R^2 [kg/m]
  auto force_over_added_mass = [&](int cells_per_radius, Real &power_W) {
    FlowConfig<2> c;
    c.h_m = 0.5 / cells_per_radius;
    c.cells = {16 * cells_per_radius, 16 * cells_per_radius}; // 8 x 8 m
    c.origin_m = VecD<2>(-4, -4);
    c.viscosity_m2_s = 1e-3;
    c.sponge_width_m = 0.5;
    c.reference_speed_m_s = 0.2;
    FlowSolver<2> s(c);
    Shape2 circle;
    circle.a = 0.5;
    RigidBody2 body(circle, [=](Real t) {
      Pose2 p;
      p.centre = Eigen::Vector2d(0.5 * accel * t * t, 0);
      p.velocity = Eigen::Vector2d(accel * t, 0);
      return p;
    });
    s.add_body(&body, true);
    Real fsum = 0;
    int n = 0;
    while (s.time() < 0.2) {
      EXPECT_EQ(s.step(std::min(s.suggest_dt(), 0.005)), StepStatus::kOk);
      if (s.time() > 0.05) {
        fsum += s.loads(0).force[0];
        ++n;
      }
    }
    power_W = s.loads(0).power_W;
    return fsum / n / (-added * accel);
  };
  Real power16 = 0, power32 = 0;
  const Real r16 = force_over_added_mass(8, power16), r32 = force_over_added_mass(16, power32);
  // the smoothed mask makes the body larger by a fraction of a cell, an error of first order
  // in h (1.258 and 1.160 at D/h 16 and 32 with mask offset 0.4)
  EXPECT_GT(r16, r32);
  EXPECT_GT(r32, 1.0);
  // the first-order limit is potential flow's -m_a a plus the start-up viscous layer's force
  // and the box's, about 6 % here (1.063; 1.052 at offset 0.5). Without the inside-momentum
  // correction the fluid carried inside would add its own mass, for a limit near 2
  EXPECT_NEAR(2 * r32 - r16, 1.0, 0.1);
  // and the body does work on the fluid: power = -F u > 0
  EXPECT_GT(power16, 0);
  EXPECT_GT(power32, 0);
}

// no operator new and (without AddressSanitizer) no C allocation from any library in a step,
// with a moving body, on one thread and on two: FFTW's plans are unbuffered and one thread
// makes no OpenMP parallel region (libgomp allocates a team for each one-thread region)
void expect_steps_allocate_nothing(int threads, bool vorticity_sponge = false) {
  auto config = Cylinder{}.config(8, 100);
  config.threads = threads;
  config.vorticity_sponge = vorticity_sponge;
  FlowSolver<2> s(config);
  Shape2 plate;
  plate.kind = Shape2::Kind::kPlate;
  plate.a = 1;
  plate.b = 0.1;
  plate.pivot = 0.25;
  RigidBody2 body(plate, [](Real t) {
    Pose2 p;
    p.angle_rad = 0.3 * std::sin(2 * t);
    p.rate_rad_s = 0.6 * std::cos(2 * t);
    return p;
  });
  s.add_body(&body, true);
  for (int k = 0; k < 3; ++k)
    ASSERT_EQ(s.step(s.suggest_dt()), StepStatus::kOk);
  wbtest::AllocationCounter count;
  for (int k = 0; k < 5; ++k)
    ASSERT_EQ(s.step(s.suggest_dt()), StepStatus::kOk);
  const long long heap = count.heap_calls();
  EXPECT_EQ(count.stop(), 0) << threads << " threads: operator new";
  if (heap >= 0) {
    EXPECT_EQ(heap, 0) << threads << " threads: malloc and friends";
  }
}

TEST(Step, AllocatesNothingAfterWarmUp) { expect_steps_allocate_nothing(1); }

TEST(Step, AllocatesNothingAfterWarmUpOnTwoThreads) { expect_steps_allocate_nothing(2); }

TEST(Step, AllocatesNothingAfterWarmUpWithTheVorticitySponge) {
  expect_steps_allocate_nothing(1, true);
  expect_steps_allocate_nothing(2, true);
}

TEST(Step, HeapCounterSeesCAllocations) {
  // the counter of the test above can fail: a malloc below operator new is seen
  wbtest::AllocationCounter count;
  void *volatile p = std::malloc(64); // volatile: the pair cannot be elided
  std::free(p);
  const long long heap = count.heap_calls();
  if (heap >= 0) {
    EXPECT_EQ(heap, 1);
  }
}

TEST(Step, ReportsDivergenceAsAStatus) {
  FlowSolver<2> s(periodic_box(32, 1e-6));
  s.set_velocity(taylor_green);
  StepStatus st = StepStatus::kOk;
  for (int k = 0; k < 200 && st == StepStatus::kOk; ++k)
    st = s.step(50 * s.suggest_dt()); // far beyond the CFL limit
  EXPECT_NE(st, StepStatus::kOk);
}

TEST(Diagnostics, CflFollowsTheTimeStep) {
  FlowSolver<2> s(periodic_box(32, 0.01));
  s.set_velocity(taylor_green);
  ASSERT_EQ(s.step(s.suggest_dt()), StepStatus::kOk);
  EXPECT_NEAR(s.diagnostics().cfl, 0.5, 0.05);
  EXPECT_GT(s.diagnostics().dt_s, 0);
  EXPECT_EQ(s.diagnostics().steps, 1);
}

} // namespace

namespace {

// the same code in 3D: the Taylor-Green vortex extruded along z is an exact solution there
TEST(TaylorGreen3D, SecondOrderInSpace) {
  const Real nu = 0.1, T = 0.5;
  std::vector<Real> err;
  for (const int n : {12, 24}) {
    wb::cfd::FlowConfig<3> c;
    c.cells = {n, n, n};
    c.h_m = 2 * wb::kPi / n;
    c.viscosity_m2_s = nu;
    wb::cfd::FlowSolver<3> s(c);
    s.set_velocity([](const wb::cfd::VecD<3> &x) {
      return wb::cfd::VecD<3>(std::sin(x[0]) * std::cos(x[1]), -std::cos(x[0]) * std::sin(x[1]),
                              0.0);
    });
    while (s.time() < T - 1e-12)
      ASSERT_EQ(s.step(std::min(s.suggest_dt(), T - s.time())), wb::cfd::StepStatus::kOk);
    const Real F = std::exp(-2 * nu * s.time());
    Real e2 = 0, r2 = 0;
    const auto &g = s.grid();
    for (int a = 0; a < 3; ++a)
      for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
          for (int i = 0; i < n; ++i) {
            const auto x = g.face({i, j, k}, a);
            const Real exact = a == 0   ? F * std::sin(x[0]) * std::cos(x[1])
                               : a == 1 ? -F * std::cos(x[0]) * std::sin(x[1])
                                        : 0.0;
            const Real v = s.velocity(a)[static_cast<std::size_t>(g.index({i, j, k}))];
            e2 += (v - exact) * (v - exact);
            r2 += exact * exact;
          }
    err.push_back(std::sqrt(e2 / r2));
    EXPECT_LT(s.diagnostics().max_divergence_1_s, 1e-10);
  }
  EXPECT_NEAR(std::log2(err[0] / err[1]), 2.0, 0.15);
}

} // namespace

namespace {

// forces, their pressure part and the control-volume balance scale with the density: the
// solver's pressure is kinematic (p / rho), and every force multiplies it back
TEST(Density, ForcesAndTheirPressurePartScaleWithRho) {
  std::array<wb::cfd::VecD<2>, 2> force{}, pressure{}, cv{};
  const std::array<wb::Real, 2> rho{1.0, 1.225};
  for (std::size_t k = 0; k < 2; ++k) {
    wb::cfd::FlowConfig<2> c;
    c.h_m = 1.0 / 8;
    c.cells = {64, 48};
    c.origin_m = wb::cfd::VecD<2>(-3, -3);
    c.viscosity_m2_s = 0.02;
    c.density_kg_m3 = rho[k];
    c.far_field = [](wb::Real) { return wb::cfd::VecD<2>(1, 0); };
    c.sponge_width_m = 1;
    c.reference_speed_m_s = 1;
    wb::cfd::FlowSolver<2> s(c);
    wb::cfd::RigidBody2 body = fixed_cylinder();
    s.add_body(&body, false);
    for (int n = 0; n < 30; ++n) {
      ASSERT_EQ(s.step(0.02), wb::cfd::StepStatus::kOk);
      cv[k] = s.control_volume_force(wb::cfd::VecD<2>(-1.5, -1.5), wb::cfd::VecD<2>(1.5, 1.5));
    }
    force[k] = s.loads(0).force;
    pressure[k] = s.loads(0).pressure_force;
  }
  EXPECT_NEAR(force[1].x() / force[0].x(), 1.225, 1e-9);
  EXPECT_NEAR(pressure[1].x() / pressure[0].x(), 1.225, 1e-9);
  EXPECT_NEAR(cv[1].x() / cv[0].x(), 1.225, 1e-9);
  EXPECT_GT(pressure[0].x(), 0);
}

TEST(Step, RefusesATimeStepThatIsNotPositiveAndFinite) {
  wb::cfd::FlowConfig<2> c;
  c.cells = {16, 16};
  c.h_m = 0.1;
  c.viscosity_m2_s = 0.01;
  wb::cfd::FlowSolver<2> s(c);
  EXPECT_EQ(s.step(0.0), wb::cfd::StepStatus::kInvalidStep);
  EXPECT_EQ(s.step(-1e-3), wb::cfd::StepStatus::kInvalidStep);
  EXPECT_EQ(s.step(std::numeric_limits<wb::Real>::infinity()), wb::cfd::StepStatus::kInvalidStep);
  EXPECT_EQ(s.time(), 0.0);
  EXPECT_EQ(s.diagnostics().steps, 0);
}

} // namespace
