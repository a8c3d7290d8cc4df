// Levenberg-Marquardt, covariance and confidence intervals (engine/flight/least_squares.hpp):
// the Student t quantile against printed tables, the special functions against closed forms,
// the solver on Rosenbrock, on a linear model (where the estimate and its intervals have
// closed forms), with bounds, with failing evaluations, on a square system, and on rank
// deficient and invalid problems.
#include "flight/least_squares.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace wb {
namespace lm_test {

TEST(StudentT, QuantileMatchesPrintedTables) {
  // two-sided 95 % (p = 0.975) and others; NIST/SEMATECH e-Handbook Table 1.4.2.7.3, 3 decimals
  struct Row {
    double p, dof, t;
  };
  const Row rows[] = {{0.975, 1, 12.706},  {0.975, 2, 4.303},  {0.975, 3, 3.182},
                      {0.975, 5, 2.571},   {0.975, 10, 2.228}, {0.975, 30, 2.042},
                      {0.975, 100, 1.984}, {0.95, 10, 1.812},  {0.995, 4, 4.604},
                      {0.90, 7, 1.415},    {0.999, 20, 3.552}};
  for (const Row &r : rows) {
    EXPECT_NEAR(student_t_quantile(r.p, r.dof), r.t, 6e-4) << r.p << " " << r.dof;
    EXPECT_NEAR(student_t_quantile(1 - r.p, r.dof), -r.t, 6e-4) << r.p << " " << r.dof;
  }
  // the limit of infinitely many degrees of freedom is the normal quantile
  EXPECT_NEAR(student_t_quantile(0.975, std::numeric_limits<double>::infinity()), 1.959963984540054,
              1e-12);
  EXPECT_NEAR(student_t_quantile(0.975, 1e7), 1.959963984540054, 1e-6);
  EXPECT_GT(student_t_quantile(0.975, 1000), student_t_quantile(0.975, 1e7));
  EXPECT_EQ(student_t_quantile(0.5, 3), 0);
  EXPECT_TRUE(std::isnan(student_t_quantile(0, 3)));
  EXPECT_TRUE(std::isnan(student_t_quantile(1, 3)));
  EXPECT_TRUE(std::isnan(student_t_quantile(0.9, 0)));
}

TEST(StudentT, QuantileInvertsTheCdf) {
  for (double dof : {0.5, 1.0, 2.0, 3.5, 7.0, 25.0, 300.0, 1e5})
    for (double p : {1e-12, 1e-6, 0.01, 0.2, 0.5, 0.8, 0.975, 0.999999}) {
      const double t = student_t_quantile(p, dof);
      ASSERT_TRUE(std::isfinite(t)) << p << " " << dof;
      const double back = p < 0.5 ? student_t_cdf(t, dof) : 1 - student_t_cdf(t, dof);
      const double want = p < 0.5 ? p : 1 - p;
      EXPECT_NEAR(back, want, 1e-10 * want) << p << " " << dof;
    }
  // dof 1 is the Cauchy distribution: F(t) = 1/2 + atan(t) / pi
  for (double t : {-30.0, -1.0, 0.3, 4.0})
    EXPECT_NEAR(student_t_cdf(t, 1), 0.5 + std::atan(t) / kPi, 1e-13);
}

TEST(SpecialFunctions, ClosedForms) {
  for (double x : {0.1, 0.5, 1.0, 2.5, 10.0, 171.3})
    EXPECT_NEAR(log_gamma(x), std::lgamma(x), 1e-12 * std::max(1.0, std::abs(std::lgamma(x))));
  for (double x : {0.0, 0.05, 0.3, 0.7, 0.99, 1.0}) {
    EXPECT_NEAR(regularized_incomplete_beta(2.5, 1, x), std::pow(x, 2.5), 1e-13);
    EXPECT_NEAR(regularized_incomplete_beta(1, 3.5, x), 1 - std::pow(1 - x, 3.5), 1e-13);
  }
  EXPECT_NEAR(regularized_incomplete_beta(4.2, 4.2, 0.5), 0.5, 1e-13);
  EXPECT_NEAR(normal_quantile(0.975), 1.959963984540054, 1e-14);
  EXPECT_NEAR(normal_quantile(1e-10), -6.361340902404056, 1e-12);
  EXPECT_NEAR(normal_quantile(0.5), 0, 1e-15);
}

TEST(LevenbergMarquardt, Rosenbrock) {
  LmProblem pr;
  pr.n_params = 2;
  pr.n_residuals = 2;
  pr.residuals = [](const Eigen::VectorXd &p, Eigen::VectorXd &r) {
    r << 10 * (p[1] - p[0] * p[0]), 1 - p[0];
    return true;
  };
  LmOptions o;
  o.absolute_cost_tolerance = 1e-24;
  const LmResult res = solve_least_squares(pr, Eigen::Vector2d(-1.2, 1), o);
  EXPECT_TRUE(res.converged) << res.reason;
  EXPECT_NEAR(res.params[0], 1, 1e-8);
  EXPECT_NEAR(res.params[1], 1, 1e-8);
  EXPECT_GT(res.iterations, 3);
  EXPECT_GE(res.evaluations, res.iterations);
  // square system: no covariance, said so
  EXPECT_TRUE(std::isnan(res.ci95_half_width[0]));
  EXPECT_NE(res.reason.find("no covariance"), std::string::npos) << res.reason;
}

TEST(LevenbergMarquardt, LinearModelGivesTheClassicalIntervals) {
  // y = p0 + p1 t + p2 t^2 + noise: least squares has a closed form, and nlparci's intervals
  // are then the textbook ones, t_{0.975, m-3} s sqrt((A^T A)^-1_ii)
  const int m = 40;
  Eigen::MatrixXd a(m, 3);
  Eigen::VectorXd y(m);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  for (int i = 0; i < m; ++i) {
    const double t = 0.1 * i;
    a.row(i) << 1, t, t * t;
    y[i] = 2 - 0.7 * t + 0.3 * t * t + u(rng);
  }
  LmProblem pr;
  pr.n_params = 3;
  pr.n_residuals = m;
  pr.residuals = [&](const Eigen::VectorXd &p, Eigen::VectorXd &r) {
    r = a * p - y;
    return true;
  };
  LmOptions o;
  o.central_differences = true;
  const LmResult res = solve_least_squares(pr, Eigen::Vector3d::Zero(), o);
  ASSERT_TRUE(res.converged) << res.reason;
  const Eigen::VectorXd p_ols = a.colPivHouseholderQr().solve(y);
  const Eigen::VectorXd r_ols = a * p_ols - y;
  const double s2 = r_ols.squaredNorm() / (m - 3);
  const Eigen::MatrixXd cov = s2 * (a.transpose() * a).inverse();
  const double t = student_t_quantile(0.975, m - 3);
  EXPECT_EQ(res.dof, m - 3);
  EXPECT_NEAR(res.sigma2, s2, 1e-8 * s2);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(res.params[i], p_ols[i], 1e-9);
    EXPECT_NEAR(res.covariance(i, i), cov(i, i), 1e-6 * cov(i, i));
    EXPECT_NEAR(res.ci95_half_width[i], t * std::sqrt(cov(i, i)), 1e-6 * std::sqrt(cov(i, i)));
  }
  EXPECT_NEAR(res.covariance(0, 2), cov(0, 2), 1e-6 * std::abs(cov(0, 2)));
  EXPECT_NEAR(res.cost, 0.5 * r_ols.squaredNorm(), 1e-12);
}

TEST(LevenbergMarquardt, ExponentialDecayWithBadlyScaledParameters) {
  // y = A exp(-k t) with A ~ 1e-6 and k ~ 1e3: the scaled damping copes
  const int m = 30;
  Eigen::VectorXd t(m), y(m);
  for (int i = 0; i < m; ++i) {
    t[i] = 1e-4 * i;
    y[i] = 3e-6 * std::exp(-1.7e3 * t[i]);
  }
  LmProblem pr;
  pr.n_params = 2;
  pr.n_residuals = m;
  pr.residuals = [&](const Eigen::VectorXd &p, Eigen::VectorXd &r) {
    r = (p[0] * (-p[1] * t.array()).exp() - y.array()).matrix() / 1e-6;
    return true;
  };
  pr.fd_step = Eigen::Vector2d(1e-14, 1e-5);
  LmOptions o;
  o.absolute_cost_tolerance = 1e-26;
  const LmResult res = solve_least_squares(pr, Eigen::Vector2d(1e-6, 1e3), o);
  EXPECT_TRUE(res.converged) << res.reason;
  EXPECT_NEAR(res.params[0], 3e-6, 1e-12);
  EXPECT_NEAR(res.params[1], 1.7e3, 1e-4);
}

TEST(LevenbergMarquardt, BoundsHold) {
  LmProblem pr;
  pr.n_params = 2;
  pr.n_residuals = 2;
  pr.residuals = [](const Eigen::VectorXd &p, Eigen::VectorXd &r) {
    r << p[0] - 3, p[1] + 1;
    return true;
  };
  pr.lower = Eigen::Vector2d(-10, 0);
  pr.upper = Eigen::Vector2d(2, 10);
  const LmResult res = solve_least_squares(pr, Eigen::Vector2d(5, 5)); // start clamped
  EXPECT_TRUE(res.converged) << res.reason;
  EXPECT_DOUBLE_EQ(res.params[0], 2);
  EXPECT_DOUBLE_EQ(res.params[1], 0);
}

TEST(LevenbergMarquardt, FailedEvaluationsShrinkTheStep) {
  // r = p^2 - 2 cannot be evaluated beyond p = 1.5. From p = 0.2 the first Gauss-Newton step
  // lands at 5.1: the failure must shrink the step, and the root sqrt(2) inside is reached
  int failures = 0;
  LmProblem pr;
  pr.n_params = 1;
  pr.n_residuals = 1;
  pr.residuals = [&](const Eigen::VectorXd &p, Eigen::VectorXd &r) {
    if (p[0] > 1.5) {
      ++failures;
      return false;
    }
    r << p[0] * p[0] - 2;
    return true;
  };
  LmOptions o;
  o.initial_damping = 1e-8;
  o.absolute_cost_tolerance = 1e-24;
  const LmResult res = solve_least_squares(pr, Eigen::VectorXd::Constant(1, 0.2), o);
  EXPECT_TRUE(res.converged) << res.reason;
  EXPECT_NEAR(res.params[0], std::sqrt(2.0), 1e-9);
  EXPECT_GT(failures, 0);

  // failure at the start: reported, not thrown
  const LmResult bad = solve_least_squares(pr, Eigen::VectorXd::Constant(1, 2.0));
  EXPECT_FALSE(bad.converged);
  EXPECT_NE(bad.reason.find("start point"), std::string::npos) << bad.reason;

  // a NaN residual counts as a failure
  pr.residuals = [](const Eigen::VectorXd &p, Eigen::VectorXd &r) {
    r << std::sqrt(p[0]) - 1; // NaN for p < 0
    return true;
  };
  const LmResult nan_start = solve_least_squares(pr, Eigen::VectorXd::Constant(1, -1.0));
  EXPECT_FALSE(nan_start.converged);
  const LmResult from_positive = solve_least_squares(pr, Eigen::VectorXd::Constant(1, 4.0), o);
  EXPECT_TRUE(from_positive.converged) << from_positive.reason;
  EXPECT_NEAR(from_positive.params[0], 1, 1e-7);
}

TEST(LevenbergMarquardt, SquareNonlinearSystem) {
  // trim-like use: x^2 + y^2 = 4, x - y = 0 (Newton-like convergence, zero residual)
  LmProblem pr;
  pr.n_params = 2;
  pr.n_residuals = 2;
  pr.residuals = [](const Eigen::VectorXd &p, Eigen::VectorXd &r) {
    r << p[0] * p[0] + p[1] * p[1] - 4, p[0] - p[1];
    return true;
  };
  LmOptions o;
  o.absolute_cost_tolerance = 1e-28;
  o.central_differences = true;
  const LmResult res = solve_least_squares(pr, Eigen::Vector2d(3, 0.5), o);
  EXPECT_TRUE(res.converged) << res.reason;
  EXPECT_NEAR(res.params[0], std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(res.params[1], std::sqrt(2.0), 1e-12);
  EXPECT_LT(res.iterations, 20);
  // the Jacobian at the solution is returned (analytic: [[2x, 2y], [1, -1]])
  EXPECT_NEAR(res.jacobian(0, 0), 2 * std::sqrt(2.0), 1e-6);
  EXPECT_NEAR(res.jacobian(1, 1), -1, 1e-8);
}

TEST(LevenbergMarquardt, RankDeficientAndInvalidProblems) {
  LmProblem pr;
  pr.n_params = 2;
  pr.n_residuals = 3;
  pr.residuals = [](const Eigen::VectorXd &p, Eigen::VectorXd &r) {
    r << p[0] + p[1] - 1, 2 * (p[0] + p[1]) - 2.2, p[0] + p[1];
    return true;
  };
  const LmResult res = solve_least_squares(pr, Eigen::Vector2d(0, 0));
  EXPECT_NEAR(res.params[0] + res.params[1], (1 + 2 * 2.2) / 6, 1e-6); // the identifiable sum
  EXPECT_TRUE(std::isnan(res.covariance(0, 0)));
  EXPECT_NE(res.reason.find("rank"), std::string::npos) << res.reason;

  EXPECT_NE(solve_least_squares(pr, Eigen::Vector3d::Zero()).reason.find("invalid"),
            std::string::npos);
  LmProblem none = pr;
  none.residuals = nullptr;
  EXPECT_FALSE(solve_least_squares(none, Eigen::Vector2d::Zero()).converged);
  LmProblem crossed = pr;
  crossed.lower = Eigen::Vector2d(1, 1);
  crossed.upper = Eigen::Vector2d(0, 2);
  EXPECT_NE(solve_least_squares(crossed, Eigen::Vector2d::Zero()).reason.find("lower bound"),
            std::string::npos);
  LmProblem resizing = pr;
  resizing.residuals = [](const Eigen::VectorXd &, Eigen::VectorXd &r) {
    r.resize(1); // a callback that changes the size is an evaluation failure
    r << 1;
    return true;
  };
  EXPECT_FALSE(solve_least_squares(resizing, Eigen::Vector2d::Zero()).converged);
}

} // namespace lm_test
} // namespace wb
