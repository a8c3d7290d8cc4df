#include "flight/least_squares.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace wb {
namespace {

constexpr Real kNaN = std::numeric_limits<Real>::quiet_NaN();
constexpr Real kInf = std::numeric_limits<Real>::infinity();

bool has(const Eigen::VectorXd &v) { return v.size() > 0; }

Real lower_of(const LmProblem &pr, int i) { return has(pr.lower) ? pr.lower[i] : -kInf; }
Real upper_of(const LmProblem &pr, int i) { return has(pr.upper) ? pr.upper[i] : kInf; }

void clamp_into_box(const LmProblem &pr, Eigen::VectorXd &p) {
  for (int i = 0; i < p.size(); ++i)
    p[i] = std::clamp(p[i], lower_of(pr, i), upper_of(pr, i));
}

// one residual evaluation: the callback's answer, a size check and a finiteness check
bool evaluate(const LmProblem &pr, const Eigen::VectorXd &p, Eigen::VectorXd &r) {
  r.resize(pr.n_residuals);
  if (!pr.residuals(p, r))
    return false;
  return r.size() == pr.n_residuals && r.allFinite();
}

std::string check_problem(const LmProblem &pr, const Eigen::VectorXd &p0) {
  if (pr.n_params <= 0)
    return "n_params must be positive";
  if (pr.n_residuals <= 0)
    return "n_residuals must be positive";
  if (!pr.residuals)
    return "no residual callback";
  if (p0.size() != pr.n_params)
    return "the start point has " + std::to_string(p0.size()) + " entries, n_params is " +
           std::to_string(pr.n_params);
  if (!p0.allFinite())
    return "the start point is not finite";
  if (has(pr.lower) && pr.lower.size() != pr.n_params)
    return "lower bounds: wrong size";
  if (has(pr.upper) && pr.upper.size() != pr.n_params)
    return "upper bounds: wrong size";
  for (int i = 0; i < pr.n_params; ++i)
    if (!(lower_of(pr, i) <= upper_of(pr, i)))
      return "lower bound above upper bound for parameter " + std::to_string(i);
  if (has(pr.fd_step)) {
    if (pr.fd_step.size() != pr.n_params)
      return "fd_step: wrong size";
    for (int i = 0; i < pr.n_params; ++i)
      if (!(pr.fd_step[i] > 0) || !std::isfinite(pr.fd_step[i]))
        return "fd_step must be positive and finite";
  }
  return {};
}

// MINPACK's gradient test: the largest cosine between r and a column of J
Real gradient_cosine(const Eigen::MatrixXd &jac, const Eigen::VectorXd &r) {
  const Real rn = r.norm();
  if (rn == 0)
    return 0;
  Real worst = 0;
  for (int i = 0; i < jac.cols(); ++i) {
    const Real cn = jac.col(i).norm();
    if (cn > 0)
      worst = std::max(worst, std::abs(jac.col(i).dot(r)) / (cn * rn));
  }
  return worst;
}

// Cov = s^2 (J^T J)^-1 from the column-pivoted QR of J; false when J is rank deficient
bool covariance_from_jacobian(const Eigen::MatrixXd &jac, Real s2, Eigen::MatrixXd &cov) {
  const int p = static_cast<int>(jac.cols());
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(jac);
  if (qr.rank() < p)
    return false;
  const Eigen::MatrixXd r = qr.matrixR().topLeftCorner(p, p).triangularView<Eigen::Upper>();
  const Eigen::MatrixXd rinv =
      r.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(p, p));
  const Eigen::MatrixXd inner = rinv * rinv.transpose(); // (R^T R)^-1
  const auto &perm = qr.colsPermutation();
  cov = s2 * (perm * inner * perm.transpose());
  return cov.allFinite();
}

} // namespace

bool finite_difference_jacobian(const LmProblem &pr, const Eigen::VectorXd &p,
                                const Eigen::VectorXd &r0, const LmOptions &o, Eigen::MatrixXd &jac,
                                int &evaluations) {
  const int n = pr.n_params;
  jac.resize(pr.n_residuals, n);
  Eigen::VectorXd q = p;
  Eigen::VectorXd rp(pr.n_residuals), rm(pr.n_residuals);
  for (int i = 0; i < n; ++i) {
    const Real h =
        has(pr.fd_step) ? pr.fd_step[i] : o.fd_relative_step * std::max(std::abs(p[i]), Real(1));
    const bool up_ok = p[i] + h <= upper_of(pr, i);
    const bool down_ok = p[i] - h >= lower_of(pr, i);
    bool up_done = false, down_done = false;
    if (up_ok) {
      q[i] = p[i] + h;
      ++evaluations;
      up_done = evaluate(pr, q, rp);
    }
    if (down_ok && (o.central_differences || !up_done)) {
      q[i] = p[i] - h;
      ++evaluations;
      down_done = evaluate(pr, q, rm);
    }
    q[i] = p[i];
    if (up_done && down_done && o.central_differences)
      jac.col(i) = (rp - rm) / (2 * h);
    else if (up_done)
      jac.col(i) = (rp - r0) / h;
    else if (down_done)
      jac.col(i) = (r0 - rm) / h;
    else
      return false;
  }
  return true;
}

LmResult solve_least_squares(const LmProblem &pr, const Eigen::VectorXd &p0, const LmOptions &o) {
  LmResult res;
  res.params = p0;
  res.dof = pr.n_residuals - pr.n_params;
  if (const std::string bad = check_problem(pr, p0); !bad.empty()) {
    res.reason = "invalid problem: " + bad;
    return res;
  }
  const int n = pr.n_params;
  const auto budget_left = [&] {
    return o.max_evaluations <= 0 || res.evaluations < o.max_evaluations;
  };

  Eigen::VectorXd p = p0;
  clamp_into_box(pr, p);
  Eigen::VectorXd r(pr.n_residuals);
  ++res.evaluations;
  if (!evaluate(pr, p, r)) {
    res.params = p;
    res.reason = "the residuals could not be evaluated at the start point";
    return res;
  }
  Real cost = 0.5 * r.squaredNorm();
  Eigen::MatrixXd jac;
  const auto finish = [&](bool converged, std::string why) {
    res.params = p;
    res.residuals = r;
    res.cost = cost;
    res.converged = converged;
    res.reason = std::move(why);
    res.jacobian = jac;
    res.covariance = Eigen::MatrixXd::Constant(n, n, kNaN);
    res.ci95_half_width = Eigen::VectorXd::Constant(n, kNaN);
    res.sigma2 = kNaN;
    if (!o.compute_covariance || jac.rows() != pr.n_residuals)
      return res;
    if (res.dof <= 0) {
      res.reason += "; no covariance: n_residuals <= n_params";
      return res;
    }
    res.sigma2 = r.squaredNorm() / res.dof;
    Eigen::MatrixXd cov;
    if (!covariance_from_jacobian(jac, res.sigma2, cov)) {
      res.reason += "; no covariance: the Jacobian is rank deficient";
      return res;
    }
    res.covariance = cov;
    const Real t = student_t_quantile(0.5 * (1 + o.confidence_level), res.dof);
    res.ci95_half_width = t * cov.diagonal().cwiseMax(0).cwiseSqrt();
    return res;
  };

  if (!finite_difference_jacobian(pr, p, r, o, jac, res.evaluations)) {
    jac.resize(0, 0);
    return finish(false, "the Jacobian could not be evaluated at the start point");
  }
  if (cost <= o.absolute_cost_tolerance)
    return finish(true, "cost below the absolute tolerance");

  Eigen::VectorXd d2 = jac.colwise().squaredNorm().transpose();
  for (int i = 0; i < n; ++i)
    if (!(d2[i] > 0))
      d2[i] = 1; // a parameter without effect: plain Levenberg damping on it
  Real mu = o.initial_damping, nu = 2;
  Eigen::MatrixXd aug(pr.n_residuals + n, n);
  Eigen::VectorXd rhs(pr.n_residuals + n);
  Eigen::VectorXd r_new(pr.n_residuals);

  while (res.iterations < o.max_iterations) {
    if (gradient_cosine(jac, r) <= o.gradient_tolerance)
      return finish(true, "gradient below tolerance");
    if (!budget_left())
      return finish(false, "evaluation budget exhausted");
    aug.topRows(pr.n_residuals) = jac;
    aug.bottomRows(n).setZero();
    aug.bottomRows(n).diagonal() = (mu * d2).cwiseSqrt();
    rhs.head(pr.n_residuals) = -r;
    rhs.tail(n).setZero();
    Eigen::VectorXd dp = aug.colPivHouseholderQr().solve(rhs);
    Eigen::VectorXd p_new = p + dp;
    clamp_into_box(pr, p_new);
    dp = p_new - p;
    if (!dp.allFinite())
      return finish(false, "the step is not finite");
    if (dp.norm() <= o.step_tolerance * (p.norm() + o.step_tolerance))
      return finish(true, "step below tolerance");
    ++res.iterations;
    ++res.evaluations;
    const bool ok = evaluate(pr, p_new, r_new);
    const Real cost_new = ok ? 0.5 * r_new.squaredNorm() : kInf;
    const Real predicted = -(dp.dot(jac.transpose() * r) + 0.5 * (jac * dp).squaredNorm());
    const Real rho = predicted > 0 ? (cost - cost_new) / predicted : -1;
    if (ok && cost_new < cost && rho > 0) {
      const Real decrease = cost - cost_new;
      p = p_new;
      r = r_new;
      cost = cost_new;
      mu *= std::max(Real(1) / 3, 1 - std::pow(2 * rho - 1, 3));
      nu = 2;
      if (!budget_left())
        return finish(false, "evaluation budget exhausted");
      if (!finite_difference_jacobian(pr, p, r, o, jac, res.evaluations)) {
        jac.resize(0, 0);
        return finish(false, "the Jacobian could not be evaluated");
      }
      d2 = d2.cwiseMax(jac.colwise().squaredNorm().transpose());
      if (cost <= o.absolute_cost_tolerance)
        return finish(true, "cost below the absolute tolerance");
      if (decrease <= o.cost_tolerance * (cost + decrease))
        return finish(true, "relative cost decrease below tolerance");
    } else {
      mu *= nu;
      nu *= 2;
      if (mu > 1e30)
        return finish(false, ok ? "no decrease found (damping limit)"
                                : "the residuals could not be evaluated near the current point");
    }
  }
  return finish(false, "maximum iterations reached");
}

// ---- special functions ------------------------------------------------------------------

Real log_gamma(Real x) {
  if (!(x > 0))
    return kNaN;
  if (x < 0.5) // reflection: Gamma(x) Gamma(1 - x) = pi / sin(pi x)
    return std::log(kPi / std::sin(kPi * x)) - log_gamma(1 - x);
  static constexpr Real c[9] = {0.99999999999980993,  676.5203681218851,     -1259.1392167224028,
                                771.32342877765313,   -176.61502916214059,   12.507343278686905,
                                -0.13857109526572012, 9.9843695780195716e-6, 1.5056327351493116e-7};
  x -= 1;
  Real a = c[0];
  const Real t = x + 7.5;
  for (int i = 1; i < 9; ++i)
    a += c[i] / (x + i);
  return 0.5 * std::log(2 * kPi) + (x + 0.5) * std::log(t) - t + std::log(a);
}

namespace {

// continued fraction of I_x(a, b) (modified Lentz; converges for x < (a + 1) / (a + b + 2))
Real beta_continued_fraction(Real a, Real b, Real x) {
  constexpr Real tiny = 1e-300, eps = 1e-16;
  const Real qab = a + b, qap = a + 1, qam = a - 1;
  Real c = 1, d = 1 - qab * x / qap;
  if (std::abs(d) < tiny)
    d = tiny;
  d = 1 / d;
  Real h = d;
  // one term of Lentz's recurrence: returns the factor it multiplies h by
  auto term = [&](Real aa) {
    d = 1 + aa * d;
    if (std::abs(d) < tiny)
      d = tiny;
    c = 1 + aa / c;
    if (std::abs(c) < tiny)
      c = tiny;
    d = 1 / d;
    return d * c;
  };
  for (int m = 1; m <= 10000; ++m) {
    const Real m2 = 2.0 * m;
    h *= term(m * (b - m) * x / ((qam + m2) * (a + m2)));                      // even step
    const Real del = term(-(a + m) * (qab + m) * x / ((a + m2) * (qap + m2))); // odd step
    h *= del;
    if (std::abs(del - 1) < eps)
      break;
  }
  return h;
}

// upper tail P(T > t) for t >= 0, accurate far into the tail
Real t_upper_tail(Real t, Real dof) {
  if (std::isinf(dof))
    return 0.5 * std::erfc(t / std::sqrt(2.0));
  const Real x = dof / (dof + t * t);
  return 0.5 * regularized_incomplete_beta(0.5 * dof, 0.5, x);
}

Real t_pdf(Real t, Real dof) {
  if (std::isinf(dof))
    return std::exp(-0.5 * t * t) / std::sqrt(2 * kPi);
  return std::exp(log_gamma(0.5 * (dof + 1)) - log_gamma(0.5 * dof) - 0.5 * std::log(dof * kPi) -
                  0.5 * (dof + 1) * std::log1p(t * t / dof));
}

} // namespace

Real regularized_incomplete_beta(Real a, Real b, Real x) {
  if (!(a > 0) || !(b > 0) || !(x >= 0) || !(x <= 1))
    return kNaN;
  if (x == 0 || x == 1)
    return x;
  const Real ln_front =
      log_gamma(a + b) - log_gamma(a) - log_gamma(b) + a * std::log(x) + b * std::log1p(-x);
  const Real front = std::exp(ln_front);
  if (x < (a + 1) / (a + b + 2))
    return front * beta_continued_fraction(a, b, x) / a;
  return 1 - front * beta_continued_fraction(b, a, 1 - x) / b;
}

Real student_t_cdf(Real t, Real dof) {
  if (!(dof > 0) || std::isnan(t))
    return kNaN;
  const Real tail = t_upper_tail(std::abs(t), dof);
  return t >= 0 ? 1 - tail : tail;
}

Real normal_quantile(Real prob) {
  if (!(prob > 0) || !(prob < 1))
    return kNaN;
  if (prob > 0.5)
    return -normal_quantile(1 - prob);
  static constexpr Real a[6] = {-3.969683028665376e+01, 2.209460984245205e+02,
                                -2.759285104469687e+02, 1.383577518672690e+02,
                                -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr Real b[5] = {-5.447609879822406e+01, 1.615858368580409e+02,
                                -1.556989798598866e+02, 6.680131188771972e+01,
                                -1.328068155288572e+01};
  static constexpr Real c[6] = {-7.784894002430293e-03, -3.223964580411365e-01,
                                -2.400758277161838e+00, -2.549732539343734e+00,
                                4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr Real d[4] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                                3.754408661907416e+00};
  Real x;
  if (prob < 0.02425) {
    const Real q = std::sqrt(-2 * std::log(prob));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  } else {
    const Real q = prob - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
  }
  // one Halley step on Phi(x) = prob (Phi from erfc: accurate for the lower tail)
  const Real e = 0.5 * std::erfc(-x / std::sqrt(2.0)) - prob;
  const Real u = e * std::sqrt(2 * kPi) * std::exp(0.5 * x * x);
  return x - u / (1 + 0.5 * x * u);
}

Real student_t_quantile(Real prob, Real dof) {
  if (!(prob > 0) || !(prob < 1) || !(dof > 0))
    return kNaN;
  if (prob == 0.5)
    return 0;
  if (std::isinf(dof))
    return normal_quantile(prob);
  const Real sign = prob > 0.5 ? 1 : -1;
  const Real q = prob > 0.5 ? 1 - prob : prob; // upper-tail probability of |t|
  if (dof == 1)
    return sign / std::tan(kPi * q); // cot(pi q): no cancellation in 0.5 - q
  if (dof == 2)
    return sign * (1 - 2 * q) / std::sqrt(2 * q * (1 - q));
  // start: the normal quantile with the first Cornish-Fisher terms (Hill 1970)
  const Real z = -normal_quantile(q);
  Real t = z + (z * z * z + z) / (4 * dof) +
           (5 * std::pow(z, 5) + 16 * z * z * z + 3 * z) / (96 * dof * dof);
  // bracket [lo, hi] with tail(lo) > q > tail(hi); Newton on tail(t) - q, bisection fallback
  Real lo = 0, hi = std::max(t, Real(1));
  while (t_upper_tail(hi, dof) > q && hi < 1e300)
    hi *= 2;
  if (!(t > lo && t < hi))
    t = 0.5 * (lo + hi);
  for (int it = 0; it < 200; ++it) {
    const Real g = t_upper_tail(t, dof) - q;
    if (g > 0)
      lo = t;
    else
      hi = t;
    const Real slope = -t_pdf(t, dof);
    Real next = slope != 0 ? t - g / slope : 0.5 * (lo + hi);
    if (!(next > lo && next < hi))
      next = 0.5 * (lo + hi);
    if (std::abs(next - t) <= 1e-15 * std::max(Real(1), std::abs(t))) {
      t = next;
      break;
    }
    t = next;
  }
  return sign * t;
}

} // namespace wb
