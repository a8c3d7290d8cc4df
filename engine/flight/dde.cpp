#include "flight/dde.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace wb {

DdeRk4::DdeRk4(int dim, int n_delays, Real h, int max_steps)
    : dim_(std::max(dim, 0)), n_delays_(std::max(n_delays, 0)), max_steps_(std::max(max_steps, 0)),
      h_(h), tau_(static_cast<std::size_t>(n_delays_), 0.0), y_(dim_, max_steps_ + 1),
      f_(dim_, max_steps_ + 1), lag_(dim_, n_delays_), k2_(dim_), k3_(dim_), k4_(dim_),
      stage_(dim_), tmp_(dim_), hist_(dim_) {
  y_.setZero();
  f_.setZero();
  lag_.setZero();
}

DdeStatus DdeRk4::start(const Rhs &f, Real t0, const Eigen::VectorXd &y0,
                        std::span<const Real> delays) {
  if (y0.size() != dim_) {
    reason_ = "initial state has " + std::to_string(y0.size()) + " entries, dim is " +
              std::to_string(dim_);
    return DdeStatus::kInvalid;
  }
  constant_history_ = true;
  phi_ = nullptr;
  y_.col(0) = y0;
  return begin(f, t0, delays);
}

DdeStatus DdeRk4::start_with_history(const Rhs &f, Real t0, const History &phi,
                                     std::span<const Real> delays) {
  if (!phi) {
    reason_ = "no history function";
    return DdeStatus::kInvalid;
  }
  constant_history_ = false;
  phi_ = phi;
  phi_(t0, tmp_);
  if (tmp_.size() != dim_) {
    reason_ = "the history function returned a wrong size";
    return DdeStatus::kInvalid;
  }
  y_.col(0) = tmp_;
  return begin(f, t0, delays);
}

DdeStatus DdeRk4::begin(const Rhs &f, Real t0, std::span<const Real> delays) {
  n_ = 0;
  complete_ = 0;
  t0_ = t0;
  reason_.clear();
  if (!f) {
    reason_ = "no right-hand side";
    return DdeStatus::kInvalid;
  }
  if (!(h_ > 0) || !std::isfinite(h_) || dim_ <= 0) {
    reason_ = "the step h must be positive and finite and dim positive";
    return DdeStatus::kInvalid;
  }
  if (static_cast<int>(delays.size()) != n_delays_) {
    reason_ =
        "expected " + std::to_string(n_delays_) + " delays, got " + std::to_string(delays.size());
    return DdeStatus::kInvalid;
  }
  for (int j = 0; j < n_delays_; ++j) {
    const Real tau = delays[static_cast<std::size_t>(j)];
    // a delay within 1e-9 h below h still looks back only to complete intervals (s <= 1 + 1e-9)
    if (!std::isfinite(tau) || tau < 0 || (tau > 0 && tau < h_ * (1 - 1e-9))) {
      reason_ = "delay " + std::to_string(j) + " = " + std::to_string(tau) +
                " must be 0 or at least the step h = " + std::to_string(h_) +
                " (refine the step: the method of steps does not extrapolate the current step)";
      return DdeStatus::kInvalid;
    }
    tau_[static_cast<std::size_t>(j)] = tau;
  }
  f_rhs_ = f;
  stage_ = y_.col(0);
  lags_at(t0_);
  eval(t0_, stage_, tmp_);
  f_.col(0) = tmp_;
  if (!y_.col(0).allFinite() || !tmp_.allFinite()) {
    reason_ = "the initial state or its derivative is not finite";
    return DdeStatus::kNonFinite;
  }
  return DdeStatus::kOk;
}

void DdeRk4::hermite(int j, Real s, Eigen::Ref<Eigen::VectorXd> out) const {
  const Real s2 = s * s, s3 = s2 * s;
  const Real h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s;
  const Real h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
  out = h00 * y_.col(j) + (h_ * h10) * f_.col(j) + h01 * y_.col(j + 1) + (h_ * h11) * f_.col(j + 1);
}

void DdeRk4::lagged_value(Real t, Eigen::Ref<Eigen::VectorXd> out) const {
  if (t <= t0_ + 1e-9 * h_ || complete_ == 0) {
    if (constant_history_) {
      out = y_.col(0);
    } else {
      phi_(std::min(t, t0_), hist_);
      out = hist_;
    }
    return;
  }
  // only intervals whose both end derivatives are known (nodes 0..complete_)
  const Real u = (t - t0_) / h_;
  const int j = std::clamp(static_cast<int>(std::floor(u)), 0, complete_ - 1);
  hermite(j, u - j, out);
}

void DdeRk4::value_at(Real t, Eigen::VectorXd &out) const {
  out.resize(dim_);
  lagged_value(t, out);
}

void DdeRk4::lags_at(Real t_stage) {
  for (int j = 0; j < n_delays_; ++j) {
    const Real tau = tau_[static_cast<std::size_t>(j)];
    if (tau > 0)
      lagged_value(t_stage - tau, lag_.col(j));
  }
}

void DdeRk4::eval(Real t, const Eigen::VectorXd &y, Eigen::VectorXd &dydt) {
  // the positive-delay columns are already filled for this stage time (lags_at); a zero delay
  // is the stage value itself
  for (int j = 0; j < n_delays_; ++j)
    if (tau_[static_cast<std::size_t>(j)] == 0)
      lag_.col(j) = y;
  f_rhs_(t, y, lag_, dydt);
}

DdeStatus DdeRk4::step() {
  if (n_ >= max_steps_) {
    reason_ = "history buffer full (max_steps = " + std::to_string(max_steps_) + ")";
    return DdeStatus::kBufferFull;
  }
  const Real tn = t();
  const Real half = 0.5 * h_;
  // k1 = f_.col(n_), computed at the end of the previous step (or by start). The stages at
  // t_n + h/2 share their lagged values, and so do the last stage and the new node at t_n + h.
  lags_at(tn + half);
  stage_ = y_.col(n_) + half * f_.col(n_);
  eval(tn + half, stage_, k2_);
  stage_ = y_.col(n_) + half * k2_;
  eval(tn + half, stage_, k3_);
  lags_at(tn + h_);
  stage_ = y_.col(n_) + h_ * k3_;
  eval(tn + h_, stage_, k4_);
  y_.col(n_ + 1) = y_.col(n_) + (h_ / 6) * (f_.col(n_) + 2 * k2_ + 2 * k3_ + k4_);
  ++n_;
  // the derivative at the new node: the Hermite data of the new interval and the next k1
  // (its lags, at t_{n+1} - tau <= t_n, are those of the last stage)
  stage_ = y_.col(n_);
  eval(t(), stage_, tmp_);
  f_.col(n_) = tmp_;
  complete_ = n_;
  if (!stage_.allFinite() || !tmp_.allFinite()) {
    reason_ = "non-finite state at t = " + std::to_string(t());
    return DdeStatus::kNonFinite;
  }
  return DdeStatus::kOk;
}

} // namespace wb
