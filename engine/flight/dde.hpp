#pragma once
// Delay differential equations with constant delays, by the method of steps (docs/CONTROL.md,
// "DDE integration"):
//   y'(t) = f(t, y(t), y(t - tau_1), ..., y(t - tau_k)),   t > t0,
//   y(t)  = phi(t),                                       t <= t0,
// with classic fourth-order Runge-Kutta at a fixed step h and, for the lagged values, the
// piecewise cubic Hermite interpolant of the stored solution: on [t_j, t_j + h], with
// s = (t - t_j) / h,
//   y(t) = h00(s) y_j + h h10(s) f_j + h01(s) y_{j+1} + h h11(s) f_{j+1},
//   h00 = 2s^3 - 3s^2 + 1, h10 = s^3 - 2s^2 + s, h01 = -2s^3 + 3s^2, h11 = s^3 - s^2,
// f_j = f(t_j, y_j, lags) the derivative at the node. The interpolant is O(h^4) accurate, as
// RK4, so the global error stays O(h^4) (Bellen & Zennaro 2003, "Numerical methods for delay
// differential equations", §4.1: a continuous extension of order >= p - 1 keeps order p).
// Measured on y' = -y(t - 1), y = 1 for t <= 0, against the exact piecewise polynomial: order
// 4.0 (tests/flight/dde_test.cpp). When a delay is a multiple of h, the derivative jumps of
// the solution (at t0 + k tau for a history that does not meet the equation at t0) fall on
// nodes and the order holds; otherwise the order near the jumps drops locally.
//
// Every positive delay must be at least h: each stage then looks back to an interval that is
// already complete, and nothing is extrapolated from the current step. A delay of exactly 0 is
// an undelayed argument (the stage value itself). A delay in (0, h) is refused (start() says
// so); refine the step instead. The solver allocates in its constructor (history for
// max_steps steps) and nothing per step.
#include "core/types.hpp"

#include <functional>
#include <span>
#include <string>
#include <vector>

namespace wb {

enum class DdeStatus {
  kOk,
  kInvalid,    // a delay in (0, h), a wrong size, a non-positive step
  kBufferFull, // max_steps reached
  kNonFinite,  // the state or its derivative became NaN / inf
};

class DdeRk4 {
public:
  // f(t, y, lagged, dydt): lagged.col(j) = y(t - tau_j) (dim x n_delays); write dydt (sized dim)
  using Rhs = std::function<void(Real t, const Eigen::VectorXd &y, const Eigen::MatrixXd &lagged,
                                 Eigen::VectorXd &dydt)>;
  // phi(t, y) for t <= t0: the initial history
  using History = std::function<void(Real t, Eigen::VectorXd &y)>;

  DdeRk4(int dim, int n_delays, Real h, int max_steps);

  // Starts at t0 with the constant history phi(t) = y0 (t <= t0). The delays [time units of t]
  // are set here, so one solver serves many runs. kInvalid and the reason when refused.
  DdeStatus start(const Rhs &f, Real t0, const Eigen::VectorXd &y0, std::span<const Real> delays);
  // Starts with a general history (y(t0) = phi(t0)).
  DdeStatus start_with_history(const Rhs &f, Real t0, const History &phi,
                               std::span<const Real> delays);

  // One RK4 step of size h (four evaluations of f: three stages and the derivative at the new
  // node, which is the next step's first stage).
  DdeStatus step();

  // y(t) for t0 - inf < t <= t(): history before t0, the Hermite interpolant after (a general
  // history writes a scratch vector: one reader at a time).
  void value_at(Real t, Eigen::VectorXd &out) const;

  Real t() const { return t0_ + h_ * n_; }
  Real t0() const { return t0_; }
  Real h() const { return h_; }
  int steps() const { return n_; }
  int max_steps() const { return max_steps_; }
  int dim() const { return dim_; }
  // the state and its derivative at node j (0 <= j <= steps())
  Eigen::MatrixXd::ConstColXpr y(int j) const { return y_.col(j); }
  Eigen::MatrixXd::ConstColXpr dydt(int j) const { return f_.col(j); }
  const std::string &reason() const { return reason_; }

private:
  DdeStatus begin(const Rhs &f, Real t0, std::span<const Real> delays);
  void lags_at(Real t_stage); // fills the positive-delay columns of lag_
  void hermite(int j, Real s, Eigen::Ref<Eigen::VectorXd> out) const;
  void lagged_value(Real t, Eigen::Ref<Eigen::VectorXd> out) const;
  void eval(Real t, const Eigen::VectorXd &y, Eigen::VectorXd &dydt);

  int dim_, n_delays_, max_steps_;
  Real h_;
  Real t0_ = 0;
  int n_ = 0;        // nodes 0..n_ hold a state
  int complete_ = 0; // nodes 0..complete_ also hold their derivative
  Rhs f_rhs_;
  History phi_;
  bool constant_history_ = true;
  std::vector<Real> tau_;
  Eigen::MatrixXd y_, f_; // dim x (max_steps + 1): the nodes and their derivatives
  Eigen::MatrixXd lag_;   // dim x n_delays
  Eigen::VectorXd k2_, k3_, k4_, stage_, tmp_;
  mutable Eigen::VectorXd hist_; // scratch of the history function
  std::string reason_;
};

} // namespace wb
