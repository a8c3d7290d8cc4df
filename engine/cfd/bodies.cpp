#include "cfd/bodies.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace wb::cfd {

namespace {

using V2 = Eigen::Vector2d;

// distance from p to the segment [a, b] [m]; s = parameter of the nearest point in [0, 1]
Real segment_distance(const V2 &p, const V2 &a, const V2 &b, Real &s) {
  const V2 ab = b - a;
  const Real L2 = ab.squaredNorm();
  s = L2 > 0 ? std::clamp((p - a).dot(ab) / L2, 0.0, 1.0) : 0.0;
  return (p - (a + s * ab)).norm();
}

// signed distance to the ellipse x^2/A^2 + y^2/B^2 = 1: closest point by the fixed-point
// iteration on the evolute (converges in a few steps for any aspect ratio)
Real ellipse_distance(Real A, Real B, const V2 &p) {
  const Real px = std::abs(p.x()), py = std::abs(p.y());
  if (std::abs(A - B) < 1e-14 * A)
    return std::hypot(px, py) - A;
  Real tx = std::sqrt(0.5), ty = std::sqrt(0.5);
  for (int it = 0; it < 6; ++it) {
    const Real x = A * tx, y = B * ty;
    const Real ex = (A * A - B * B) * tx * tx * tx / A;
    const Real ey = (B * B - A * A) * ty * ty * ty / B;
    const Real r = std::hypot(x - ex, y - ey);
    const Real q = std::max(std::hypot(px - ex, py - ey), 1e-300);
    tx = std::clamp(((px - ex) * r / q + ex) / A, 0.0, 1.0);
    ty = std::clamp(((py - ey) * r / q + ey) / B, 0.0, 1.0);
    const Real t = std::hypot(tx, ty);
    tx /= t;
    ty /= t;
  }
  const Real d = std::hypot(px - A * tx, py - B * ty);
  return (px * px / (A * A) + py * py / (B * B) < 1) ? -d : d;
}

// NACA 4-digit symmetric half thickness y_t / c at x / c (closed trailing edge, -0.1036)
Real naca_half_thickness(Real t, Real x) {
  x = std::clamp(x, 0.0, 1.0);
  return 5 * t *
         (0.2969 * std::sqrt(x) - 0.1260 * x - 0.3516 * x * x + 0.2843 * x * x * x -
          0.1036 * x * x * x * x);
}

} // namespace

std::string shape_name(Shape2::Kind k) {
  switch (k) {
  case Shape2::Kind::kCircle:
    return "circle";
  case Shape2::Kind::kEllipse:
    return "ellipse";
  case Shape2::Kind::kPlate:
    return "plate";
  case Shape2::Kind::kNaca:
    return "naca";
  }
  return "?";
}

Real shape_distance(const Shape2 &s, const V2 &xi) {
  switch (s.kind) {
  case Shape2::Kind::kCircle:
    return xi.norm() - s.a;
  case Shape2::Kind::kEllipse:
    return ellipse_distance(s.a, s.b, xi);
  case Shape2::Kind::kPlate: {
    const Real r = 0.5 * s.b;
    const V2 le(-s.pivot + r, 0), te(s.a - s.pivot - r, 0);
    Real u;
    return segment_distance(xi, le, te, u) - r;
  }
  case Shape2::Kind::kNaca:
    break; // RigidBody2 uses its outline
  }
  return 0;
}

Real shape_extent(const Shape2 &s) {
  switch (s.kind) {
  case Shape2::Kind::kCircle:
    return s.a;
  case Shape2::Kind::kEllipse:
    return std::max(s.a, s.b);
  // the plate's rounded ends lie within its chord; the NACA section's half thickness is b a / 2
  case Shape2::Kind::kPlate:
    return std::max(s.pivot, s.a - s.pivot);
  case Shape2::Kind::kNaca:
    return std::max(s.pivot, s.a - s.pivot) + 0.5 * s.b * s.a;
  }
  return s.a;
}

namespace {
// upper surface of a NACA 00tt section of chord c, leading edge at xi = -pivot: cosine-spaced
std::vector<V2> naca_outline(const Shape2 &s) {
  const int m = 129;
  std::vector<V2> out;
  out.reserve(m);
  for (int k = 0; k < m; ++k) {
    const Real x = 0.5 * (1 - std::cos(kPi * k / (m - 1)));
    out.emplace_back(x * s.a - s.pivot, naca_half_thickness(s.b, x) * s.a);
  }
  return out;
}
} // namespace

RigidBody2::RigidBody2(Shape2 shape, Motion2 motion, std::string name)
    : shape_(shape), motion_(std::move(motion)), name_(std::move(name)) {
  if (name_.empty())
    name_ = shape_name(shape.kind);
  pose_ = motion_(0);
  if (shape_.kind == Shape2::Kind::kNaca)
    outline_ = naca_outline(shape_);
}

Real RigidBody2::signed_distance(const VecD<2> &x) const {
  const Real c = std::cos(pose_.angle_rad), s = std::sin(pose_.angle_rad);
  const V2 r = x - pose_.centre;
  const V2 xi(c * r.x() + s * r.y(), -s * r.x() + c * r.y());
  if (shape_.kind != Shape2::Kind::kNaca)
    return shape_distance(shape_, xi);
  // NACA: distance to the (mirrored) upper outline, sign from the thickness law
  const V2 q(xi.x(), std::abs(xi.y()));
  Real d = 1e300, u;
  for (std::size_t k = 0; k + 1 < outline_.size(); ++k)
    d = std::min(d, segment_distance(q, outline_[k], outline_[k + 1], u));
  const Real xc = (xi.x() + shape_.pivot) / shape_.a;
  const bool inside = xc > 0 && xc < 1 && q.y() < naca_half_thickness(shape_.b, xc) * shape_.a;
  return inside ? -d : d;
}

VecD<2> RigidBody2::velocity(const VecD<2> &x) const {
  const V2 r = x - pose_.centre;
  return pose_.velocity + pose_.rate_rad_s * V2(-r.y(), r.x());
}

Box<2> RigidBody2::bounds(Real margin) const {
  const Real e = shape_extent(shape_) + margin;
  return {pose_.centre - V2(e, e), pose_.centre + V2(e, e)};
}

Motion2 fixed_motion(V2 centre, Real angle_rad) {
  return [centre, angle_rad](Real) {
    Pose2 p;
    p.centre = centre;
    p.angle_rad = angle_rad;
    return p;
  };
}

ChordBody2::ChordBody2(int points, Real thickness_m, std::string name)
    : x_(static_cast<std::size_t>(std::max(points, 2)), V2::Zero()), v_(x_), px0_(x_), pv0_(x_),
      px1_(x_), pv1_(x_), face_(x_), inside_(x_), inside_prev_(x_), load_(x_),
      thickness_(thickness_m), name_(std::move(name)) {}

namespace {
void copy_points(const std::vector<V2> &from, std::vector<V2> &to) {
  std::copy(from.begin(),
            from.begin() + static_cast<std::ptrdiff_t>(std::min(from.size(), to.size())),
            to.begin());
}
} // namespace

void ChordBody2::set_line(const std::vector<V2> &x, const std::vector<V2> &v) {
  copy_points(x, x_);
  copy_points(v, v_);
  path_ = false;
}

void ChordBody2::set_path(Real t0_s, const std::vector<V2> &x0, const std::vector<V2> &v0,
                          Real t1_s, const std::vector<V2> &x1, const std::vector<V2> &v1) {
  copy_points(x0, px0_);
  copy_points(v0, pv0_);
  copy_points(x1, px1_);
  copy_points(v1, pv1_);
  t0_ = t0_s;
  t1_ = t1_s > t0_s ? t1_s : t0_s;
  path_ = true;
  move_to(t0_s);
}

void ChordBody2::move_to(Real t) {
  if (!path_)
    return;
  const Real s = t1_ > t0_ ? std::clamp((t - t0_) / (t1_ - t0_), 0.0, 1.0) : 1.0;
  for (std::size_t k = 0; k < x_.size(); ++k) {
    x_[k] = (1 - s) * px0_[k] + s * px1_[k];
    v_[k] = (1 - s) * pv0_[k] + s * pv1_[k];
  }
}

void ChordBody2::spread(const VecD<2> &x, const VecD<2> &f, std::vector<V2> &out) const {
  std::size_t k = 0;
  Real s = 0;
  nearest(x, k, s);
  out[k] += (1 - s) * f;
  out[k + 1] += s * f;
}

void ChordBody2::begin_loads() {
  std::fill(face_.begin(), face_.end(), V2::Zero());
  std::fill(inside_.begin(), inside_.end(), V2::Zero());
}

void ChordBody2::add_face_load(const VecD<2> &x, const VecD<2> &f) { spread(x, f, face_); }

void ChordBody2::add_inside_momentum(const VecD<2> &x, const VecD<2> &m) { spread(x, m, inside_); }

void ChordBody2::shift_inside_momentum(const VecD<2> &x, const VecD<2> &m) {
  if (inside_started_)
    spread(x, m, inside_prev_);
}

void ChordBody2::end_loads(Real dt) {
  if (!inside_started_) {
    inside_prev_ = inside_;
    inside_started_ = true;
  }
  for (std::size_t k = 0; k < load_.size(); ++k)
    load_[k] = face_[k] + (inside_[k] - inside_prev_[k]) / dt;
  inside_prev_.swap(inside_);
}

Real ChordBody2::nearest(const VecD<2> &x, std::size_t &k, Real &s) const {
  Real best = 1e300;
  for (std::size_t j = 0; j + 1 < x_.size(); ++j) {
    Real u;
    const Real d = segment_distance(x, x_[j], x_[j + 1], u);
    if (d < best) {
      best = d;
      k = j;
      s = u;
    }
  }
  return best;
}

Real ChordBody2::signed_distance(const VecD<2> &x) const {
  std::size_t k = 0;
  Real s = 0;
  return nearest(x, k, s) - 0.5 * thickness_;
}

VecD<2> ChordBody2::velocity(const VecD<2> &x) const {
  std::size_t k = 0;
  Real s = 0;
  nearest(x, k, s);
  return (1 - s) * v_[k] + s * v_[k + 1];
}

Box<2> ChordBody2::bounds(Real margin) const {
  V2 lo = x_.front(), hi = x_.front();
  for (const auto &p : x_) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Real m = margin + 0.5 * thickness_;
  return {lo - V2(m, m), hi + V2(m, m)};
}

} // namespace wb::cfd
