// The constant-delay DDE integrator (engine/flight/dde.hpp): RK4 with a cubic Hermite history,
// against the exact piecewise-polynomial solution of y' = -y(t - 1) and an exact two-delay
// system, the observed order of both, zero delays, refused delays, a full buffer, a blow-up
// and the per-step allocation count.
//
// The allocation count replaces the global operator new / delete for test_flight
// (tests/support/alloc_counter.hpp: this is the one file of the executable that includes it).
#include "flight/dde.hpp"

#include "support/alloc_counter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace wb {
namespace dde_test {

// y(t) = sum_{k=0}^{floor(t)+1} (-1)^k (t - k + 1)^k / k!  solves y' = -y(t - 1), y = 1 on t <= 0
double exact_unit_delay(double t) {
  if (t <= 0)
    return 1;
  double s = 0, fact = 1;
  const int kmax = static_cast<int>(std::floor(t)) + 1;
  for (int k = 0; k <= kmax; ++k) {
    if (k > 0)
      fact *= k;
    s += ((k % 2) ? -1.0 : 1.0) * std::pow(t - k + 1, k) / fact;
  }
  return s;
}

struct Errors {
  double nodes = 0, dense = 0;
};

Errors unit_delay_errors(double h, double t_end) {
  const int n = static_cast<int>(std::lround(t_end / h));
  DdeRk4 dde(1, 1, h, n);
  const DdeRk4::Rhs f = [](double, const Eigen::VectorXd &, const Eigen::MatrixXd &lag,
                           Eigen::VectorXd &dy) { dy[0] = -lag(0, 0); };
  const double tau[] = {1.0};
  EXPECT_EQ(dde.start(f, 0, Eigen::VectorXd::Ones(1), tau), DdeStatus::kOk) << dde.reason();
  Errors e;
  Eigen::VectorXd v;
  for (int k = 0; k < n; ++k) {
    EXPECT_EQ(dde.step(), DdeStatus::kOk);
    e.nodes = std::max(e.nodes, std::abs(dde.y(k + 1)[0] - exact_unit_delay(h * (k + 1))));
    const double tm = h * (k + 0.37); // inside the step just completed
    dde.value_at(tm, v);
    e.dense = std::max(e.dense, std::abs(v[0] - exact_unit_delay(tm)));
  }
  return e;
}

TEST(DdeRk4, UnitDelayMatchesTheExactSolutionAtFourthOrder) {
  // h divides the delay, so the derivative jumps at t = 0, 1, 2, ... fall on nodes
  const double hs[] = {1.0 / 10, 1.0 / 20, 1.0 / 40, 1.0 / 80};
  std::vector<Errors> e;
  for (double h : hs)
    e.push_back(unit_delay_errors(h, 5));
  for (std::size_t i = 0; i + 1 < e.size(); ++i) {
    const double order_nodes = std::log2(e[i].nodes / e[i + 1].nodes);
    const double order_dense = std::log2(e[i].dense / e[i + 1].dense);
    EXPECT_GT(order_nodes, 3.7) << "h = " << hs[i];
    EXPECT_LT(order_nodes, 4.3) << "h = " << hs[i];
    EXPECT_GT(order_dense, 3.7) << "h = " << hs[i];
    EXPECT_LT(order_dense, 4.3) << "h = " << hs[i];
  }
  EXPECT_LT(e.back().nodes, 1e-8);
  // value_at before the start is the history
  DdeRk4 dde(1, 1, 0.1, 10);
  const double tau[] = {1.0};
  ASSERT_EQ(dde.start([](double, const Eigen::VectorXd &, const Eigen::MatrixXd &lag,
                         Eigen::VectorXd &dy) { dy[0] = -lag(0, 0); },
                      0, Eigen::VectorXd::Ones(1), tau),
            DdeStatus::kOk);
  Eigen::VectorXd v;
  dde.value_at(-0.5, v);
  EXPECT_EQ(v[0], 1);
}

// y1 = cos(w t), y2 = sin(w t) solve
//   y1' = -w [cos(w tau1) y2(t - tau1) + sin(w tau1) y1(t - tau1)]
//   y2' =  w [cos(w tau2) y1(t - tau2) - sin(w tau2) y2(t - tau2)]
// with the same functions as history: two different delays, neither a multiple of h
struct TwoDelays {
  double w = 2, tau1 = 0.37, tau2 = 1.13;
  double error(double h, double t_end) const {
    const int n = static_cast<int>(std::lround(t_end / h));
    DdeRk4 dde(2, 2, h, n);
    const double c1 = std::cos(w * tau1), s1 = std::sin(w * tau1);
    const double c2 = std::cos(w * tau2), s2 = std::sin(w * tau2);
    const double ww = w;
    const DdeRk4::Rhs f = [=](double, const Eigen::VectorXd &, const Eigen::MatrixXd &lag,
                              Eigen::VectorXd &dy) {
      dy[0] = -ww * (c1 * lag(1, 0) + s1 * lag(0, 0));
      dy[1] = ww * (c2 * lag(0, 1) - s2 * lag(1, 1));
    };
    const DdeRk4::History phi = [ww](double t, Eigen::VectorXd &y) {
      y.resize(2);
      y << std::cos(ww * t), std::sin(ww * t);
    };
    const double taus[] = {tau1, tau2};
    EXPECT_EQ(dde.start_with_history(f, 0, phi, taus), DdeStatus::kOk) << dde.reason();
    double e = 0;
    for (int k = 0; k < n; ++k) {
      EXPECT_EQ(dde.step(), DdeStatus::kOk);
      const double t = h * (k + 1);
      e = std::max(
          e, std::hypot(dde.y(k + 1)[0] - std::cos(w * t), dde.y(k + 1)[1] - std::sin(w * t)));
    }
    return e;
  }
};

TEST(DdeRk4, TwoDelaySystemAtFourthOrder) {
  // the interpolation error constant depends on where t - tau falls inside a step, which
  // changes with h when tau is not a multiple of it: the order is the least-squares slope of
  // log(error) over log(h) across nine steps, and error / h^4 stays bounded
  const TwoDelays sys;
  const double hs[] = {0.08, 0.06, 0.04, 0.03, 0.02, 0.015, 0.01, 0.0075, 0.005};
  double sx = 0, sy = 0, sxx = 0, sxy = 0, lo = 1e300, hi = 0;
  for (double h : hs) {
    const double e = sys.error(h, 6);
    const double x = std::log(h), y = std::log(e);
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
    lo = std::min(lo, e / std::pow(h, 4));
    hi = std::max(hi, e / std::pow(h, 4));
  }
  const double n = 9;
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  EXPECT_GT(slope, 3.7);
  EXPECT_LT(slope, 4.3);
  EXPECT_LT(hi / lo, 4.0);
  // a wrong wiring of the lags (e.g. both columns at tau1) would not converge at all
  EXPECT_LT(sys.error(0.005, 6), 1e-9);
}

TEST(DdeRk4, ZeroDelayIsTheUndelayedStageValue) {
  // y' = -2 y(t - 0): exactly classic RK4, y_{n+1} = R(z) y_n with R = 1 + z + z^2/2 + ...
  const double h = 0.1, z = -2 * h;
  const double r = 1 + z + z * z / 2 + z * z * z / 6 + z * z * z * z / 24;
  DdeRk4 dde(1, 2, h, 20);
  const double taus[] = {0.0, 0.3};
  ASSERT_EQ(dde.start([](double, const Eigen::VectorXd &, const Eigen::MatrixXd &lag,
                         Eigen::VectorXd &dy) { dy[0] = -2 * lag(0, 0); },
                      0, Eigen::VectorXd::Ones(1), taus),
            DdeStatus::kOk);
  for (int k = 1; k <= 20; ++k) {
    ASSERT_EQ(dde.step(), DdeStatus::kOk);
    EXPECT_NEAR(dde.y(k)[0], std::pow(r, k), 1e-14);
  }
  EXPECT_NEAR(dde.t(), 2.0, 1e-14);
  EXPECT_NEAR(dde.dydt(20)[0], -2 * dde.y(20)[0], 1e-15);
}

TEST(DdeRk4, RefusesDelaysShorterThanTheStep) {
  DdeRk4 dde(1, 1, 0.1, 10);
  const auto f = [](double, const Eigen::VectorXd &, const Eigen::MatrixXd &lag,
                    Eigen::VectorXd &dy) { dy[0] = -lag(0, 0); };
  const double short_tau[] = {0.05};
  EXPECT_EQ(dde.start(f, 0, Eigen::VectorXd::Ones(1), short_tau), DdeStatus::kInvalid);
  EXPECT_NE(dde.reason().find("at least the step"), std::string::npos) << dde.reason();
  const double negative[] = {-1.0};
  EXPECT_EQ(dde.start(f, 0, Eigen::VectorXd::Ones(1), negative), DdeStatus::kInvalid);
  const double two[] = {0.2, 0.3};
  EXPECT_EQ(dde.start(f, 0, Eigen::VectorXd::Ones(1), two), DdeStatus::kInvalid);
  const double ok[] = {0.1};
  EXPECT_EQ(dde.start(f, 0, Eigen::VectorXd::Ones(2), ok), DdeStatus::kInvalid); // wrong size
  EXPECT_EQ(dde.start(f, 0, Eigen::VectorXd::Ones(1), ok), DdeStatus::kOk);
}

TEST(DdeRk4, FullBufferAndBlowUpAreReported) {
  const auto decay = [](double, const Eigen::VectorXd &, const Eigen::MatrixXd &lag,
                        Eigen::VectorXd &dy) { dy[0] = -lag(0, 0); };
  DdeRk4 small(1, 1, 0.1, 3);
  const double tau[] = {1.0};
  ASSERT_EQ(small.start(decay, 0, Eigen::VectorXd::Ones(1), tau), DdeStatus::kOk);
  for (int k = 0; k < 3; ++k)
    EXPECT_EQ(small.step(), DdeStatus::kOk);
  EXPECT_EQ(small.step(), DdeStatus::kBufferFull);
  EXPECT_EQ(small.steps(), 3);

  // y' = y(t - 0.1)^2 y(t)^2 from y = 1: finite-time blow-up, then inf / NaN
  DdeRk4 blow(1, 1, 0.05, 10000);
  const double tau2[] = {0.1};
  ASSERT_EQ(blow.start([](double, const Eigen::VectorXd &y, const Eigen::MatrixXd &lag,
                          Eigen::VectorXd &dy) { dy[0] = y[0] * y[0] * lag(0, 0) * lag(0, 0); },
                       0, Eigen::VectorXd::Ones(1), tau2),
            DdeStatus::kOk);
  DdeStatus st = DdeStatus::kOk;
  for (int k = 0; k < 10000 && st == DdeStatus::kOk; ++k)
    st = blow.step();
  EXPECT_EQ(st, DdeStatus::kNonFinite);
  EXPECT_FALSE(blow.reason().empty());
}

TEST(DdeRk4, StepDoesNotAllocate) {
  {
    wbtest::AllocationCounter probe;
    auto p = std::make_unique<double>(1.0);
    if (probe.stop() == 0)
      FAIL() << "the allocation counter counts nothing: operator new is not replaced";
  }
  const int n = 2000;
  DdeRk4 dde(4, 2, 1e-3, n);
  const DdeRk4::Rhs f = [](double, const Eigen::VectorXd &y, const Eigen::MatrixXd &lag,
                           Eigen::VectorXd &dy) {
    dy[0] = y[1];
    dy[1] = -5 * y[1] + 9.8 * std::sin(lag(2, 0));
    dy[2] = y[3];
    dy[3] = -20 * lag(3, 1) - 400 * lag(2, 0) - 250 * y[1];
  };
  const double taus[] = {0.02, 0.005};
  Eigen::VectorXd y0(4);
  y0 << 0, 0, 0.3, 0;
  ASSERT_EQ(dde.start(f, 0, y0, taus), DdeStatus::kOk);
  ASSERT_EQ(dde.step(), DdeStatus::kOk);
  Eigen::VectorXd probe(4);
  wbtest::AllocationCounter counter;
  double sink = 0;
  for (int k = 1; k < n; ++k) {
    (void)dde.step();
    sink += dde.y(k)[2];
  }
  dde.value_at(0.5, probe); // already sized: no allocation either
  const long long allocations = counter.stop();
  EXPECT_TRUE(std::isfinite(sink + probe[2]));
  EXPECT_EQ(allocations, 0);
}

} // namespace dde_test
} // namespace wb
