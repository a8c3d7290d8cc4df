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

  // Distributed loads, for a structure coupled to the flow (optional). When samples_loads()
  // is true the solver reports, in every step between begin_loads() and end_loads(dt): each
  // penalization reaction on the body at its face x, stage weight applied (add_face_load,
  // [N/m in 2D, N in 3D] over the step), and at the step's end the momentum of the fluid at
  // each face inside the mask (add_inside_momentum [N s/m in 2D]). The body's load is the
  // sum of the first plus the change of the second over dt, as in BodyLoads::force.
  virtual bool samples_loads() const { return false; }
  virtual void begin_loads() {}
  virtual void add_face_load(const VecD<dim> &x, const VecD<dim> &f) {
    (void)x;
    (void)f;
  }
  virtual void add_inside_momentum(const VecD<dim> &x, const VecD<dim> &m) {
    (void)x;
    (void)m;
  }
  virtual void end_loads(Real dt) { (void)dt; }
  // the inside fluid's momentum at the last step's end changed by m at x (a uniform velocity
  // added to the flow, FlowSolver::add_uniform_velocity)
  virtual void shift_inside_momentum(const VecD<dim> &x, const VecD<dim> &m) {
    (void)x;
    (void)m;
  }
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
// the segment nearest to x. Set by the structure every (sub)step: set_line() for a fixed line,
// or set_path() for a line moving over a time step (the solver's stages see the points and
// velocities interpolated linearly in time between the step's two lines).
//
// It samples its distributed load (Body::samples_loads): each face's force goes to the two
// points of its nearest segment with the linear weights (1 - s, s), so nodal_loads() are the
// point forces [N/m per unit span] whose sum is the solver's BodyLoads::force. The sampling
// keeps the inside fluid's momentum of the previous step; copy the body to save and restore it
// with the flow (sub-iterations).
class ChordBody2 final : public Body<2> {
public:
  ChordBody2(int points, Real thickness_m, std::string name = "chord");
  std::string name() const override { return name_; }
  void move_to(Real t) override;
  void set_line(const std::vector<Eigen::Vector2d> &x, const std::vector<Eigen::Vector2d> &v);
  // line x0, v0 at t0 [s] moving to x1, v1 at t1 > t0; move_to(t) interpolates (and holds the
  // end lines outside [t0, t1])
  void set_path(Real t0_s, const std::vector<Eigen::Vector2d> &x0,
                const std::vector<Eigen::Vector2d> &v0, Real t1_s,
                const std::vector<Eigen::Vector2d> &x1, const std::vector<Eigen::Vector2d> &v1);
  Real signed_distance(const VecD<2> &x) const override;
  VecD<2> velocity(const VecD<2> &x) const override;
  Box<2> bounds(Real margin) const override;
  VecD<2> reference_point() const override { return x_.front(); }
  const std::vector<Eigen::Vector2d> &points() const { return x_; }
  Real thickness() const { return thickness_; }

  bool samples_loads() const override { return true; }
  void begin_loads() override;
  void add_face_load(const VecD<2> &x, const VecD<2> &f) override;
  void add_inside_momentum(const VecD<2> &x, const VecD<2> &m) override;
  void end_loads(Real dt) override;
  void shift_inside_momentum(const VecD<2> &x, const VecD<2> &m) override;
  // point forces of the fluid on the chord at its points, last step [N/m per unit span]
  const std::vector<Eigen::Vector2d> &nodal_loads() const { return load_; }

private:
  // nearest segment k and parameter s in [0, 1] of x; distance [m]
  Real nearest(const VecD<2> &x, std::size_t &k, Real &s) const;
  void spread(const VecD<2> &x, const VecD<2> &f, std::vector<Eigen::Vector2d> &out) const;
  std::vector<Eigen::Vector2d> x_, v_;
  std::vector<Eigen::Vector2d> px0_, pv0_, px1_, pv1_; // path ends (set_path)
  Real t0_ = 0, t1_ = 0;
  bool path_ = false;
  std::vector<Eigen::Vector2d> face_, inside_, inside_prev_, load_;
  bool inside_started_ = false;
  Real thickness_;
  std::string name_;
};

} // namespace wb::cfd
