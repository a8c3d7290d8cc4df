#pragma once
// Immersed bodies of the CFD solver, each described by a signed distance d(x) [m] (negative
// inside) and a solid velocity field u_s(x) [m/s] at the current time. The solver turns d into
// a smoothed mask chi (cfd/navier_stokes.hpp) and penalises u - u_s where chi > 0.
//
// 2D shapes live in a body frame (xi, eta) that moves rigidly with a pose (centre, angle) and
// its rates: circle, ellipse, flat plate with rounded (semicircular) edges and the symmetric
// NACA 4-digit section. ChordBody2 is a deformable chord line of given thickness whose
// points and velocities are set every step by the beam solver (cfd/chord_body.hpp users).
#include "cfd/grid.hpp"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace wb::cfd {

template <int dim> struct Box {
  VecD<dim> lo, hi; // [m]
};

template <int dim> class Body {
public:
  virtual ~Body() = default;
  virtual std::string name() const = 0;
  // moves the body to time t [s] (rigid pose, or nothing for a body shaped from outside)
  virtual void move_to(Real t) = 0;
  // signed distance to the surface [m], negative inside
  virtual Real signed_distance(const VecD<dim> &x) const = 0;
  // velocity of the solid at x [m/s] (rigid-body field, or the chord's interpolated one)
  virtual VecD<dim> velocity(const VecD<dim> &x) const = 0;
  // a box that holds every point with d < margin [m]
  virtual Box<dim> bounds(Real margin) const = 0;
  // point about which moments are reported [m]
  virtual VecD<dim> reference_point() const = 0;
};

// rigid pose in 2D: centre [m], angle [rad] (body xi axis from the global x axis,
// anticlockwise), and their time derivatives
struct Pose2 {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  Real angle_rad = 0;
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero(); // [m/s]
  Real rate_rad_s = 0;
};
using Motion2 = std::function<Pose2(Real t)>;

// body-frame shapes (signed distance in the body frame)
struct Shape2 {
  enum class Kind { kCircle, kEllipse, kPlate, kNaca };
  Kind kind = Kind::kCircle;
  Real a = 0.5; // circle radius; ellipse semi-axis along xi; plate and NACA chord [m]
  Real b = 0.5; // ellipse semi-axis along eta; plate thickness [m]; NACA thickness/chord [-]
  // plate and NACA: the chord runs from xi = -pivot to xi = a - pivot (pivot [m] from the
  // leading edge: the pose's centre is the pivot)
  Real pivot = 0;
};
Real shape_distance(const Shape2 &s, const Eigen::Vector2d &xi);
Real shape_extent(const Shape2 &s); // radius of a circle about the pivot holding the shape [m]
std::string shape_name(Shape2::Kind k);

class RigidBody2 final : public Body<2> {
public:
  RigidBody2(Shape2 shape, Motion2 motion, std::string name = {});
  std::string name() const override { return name_; }
  void move_to(Real t) override { pose_ = motion_(t); }
  Real signed_distance(const VecD<2> &x) const override;
  VecD<2> velocity(const VecD<2> &x) const override;
  Box<2> bounds(Real margin) const override;
  VecD<2> reference_point() const override { return pose_.centre; }
  const Pose2 &pose() const { return pose_; }
  const Shape2 &shape() const { return shape_; }

private:
  Shape2 shape_;
  Motion2 motion_;
  std::string name_;
  Pose2 pose_;
  std::vector<Eigen::Vector2d> outline_; // NACA upper surface in the body frame [m]
};

// a fixed pose
Motion2 fixed_motion(Eigen::Vector2d centre, Real angle_rad = 0);

// A deformable chord: a polyline of points x_k [m] with velocities v_k [m/s], swept by a disc
// of diameter `thickness` [m] (rounded ends). The velocity at x is interpolated linearly along
// the segment nearest to x. Set by the structure every (sub)step via set_line().
class ChordBody2 final : public Body<2> {
public:
  ChordBody2(int points, Real thickness_m, std::string name = "chord");
  std::string name() const override { return name_; }
  void move_to(Real) override {}
  void set_line(const std::vector<Eigen::Vector2d> &x, const std::vector<Eigen::Vector2d> &v);
  Real signed_distance(const VecD<2> &x) const override;
  VecD<2> velocity(const VecD<2> &x) const override;
  Box<2> bounds(Real margin) const override;
  VecD<2> reference_point() const override { return x_.front(); }
  const std::vector<Eigen::Vector2d> &points() const { return x_; }
  Real thickness() const { return thickness_; }

private:
  // nearest segment k and parameter s in [0, 1] of x; squared distance
  Real nearest(const VecD<2> &x, std::size_t &k, Real &s) const;
  std::vector<Eigen::Vector2d> x_, v_;
  Real thickness_;
  std::string name_;
};

} // namespace wb::cfd
