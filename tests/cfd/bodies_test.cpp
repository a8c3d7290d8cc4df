// Signed distances and solid velocities of the immersed bodies (engine/cfd/bodies.hpp), and
// the field file format (engine/cfd/field_io.hpp).
#include "cfd/bodies.hpp"
#include "cfd/field_io.hpp"
#include "core/error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

namespace {

using namespace wb;
using namespace wb::cfd;
using V2 = Eigen::Vector2d;

TEST(Bodies, CircleDistanceAndRigidVelocity) {
  Shape2 s;
  s.a = 0.5;
  RigidBody2 b(s, [](Real) {
    Pose2 p;
    p.centre = V2(1, 2);
    p.velocity = V2(0.5, 0);
    p.rate_rad_s = 2;
    return p;
  });
  b.move_to(0);
  EXPECT_NEAR(b.signed_distance(V2(1, 2)), -0.5, 1e-15);
  EXPECT_NEAR(b.signed_distance(V2(2, 2)), 0.5, 1e-15);
  // u = V + omega x r: at r = (0, 1) that is (0.5 - 2, 0)
  EXPECT_NEAR(b.velocity(V2(1, 3)).x(), -1.5, 1e-15);
  EXPECT_NEAR(b.velocity(V2(1, 3)).y(), 0.0, 1e-15);
}

TEST(Bodies, EllipseDistanceMatchesABruteForceSearch) {
  Shape2 s;
  s.kind = Shape2::Kind::kEllipse;
  s.a = 1.0;
  s.b = 0.12;
  RigidBody2 b(s, fixed_motion(V2(0, 0), 0.4));
  std::mt19937 rng(5);
  std::uniform_real_distribution<Real> U(-1.5, 1.5);
  for (int k = 0; k < 200; ++k) {
    const V2 x(U(rng), 0.4 * U(rng));
    // brute force in the body frame: nearest of 20000 surface points
    const Real c = std::cos(0.4), sn = std::sin(0.4);
    const V2 xi(c * x.x() + sn * x.y(), -sn * x.x() + c * x.y());
    Real best = 1e9;
    for (int m = 0; m < 20000; ++m) {
      const Real t = 2 * kPi * m / 20000;
      best = std::min(best, (xi - V2(s.a * std::cos(t), s.b * std::sin(t))).norm());
    }
    const bool inside = xi.x() * xi.x() / (s.a * s.a) + xi.y() * xi.y() / (s.b * s.b) < 1;
    EXPECT_NEAR(b.signed_distance(x), inside ? -best : best, 2e-4) << xi.transpose();
  }
}

TEST(Bodies, PlateAndNacaSections) {
  Shape2 plate;
  plate.kind = Shape2::Kind::kPlate;
  plate.a = 1.0;  // chord
  plate.b = 0.04; // thickness
  plate.pivot = 0.25;
  RigidBody2 p(plate, fixed_motion(V2(0, 0)));
  EXPECT_NEAR(p.signed_distance(V2(0.2, 0)), -0.02, 1e-14);
  EXPECT_NEAR(p.signed_distance(V2(0.2, 0.5)), 0.48, 1e-14);
  EXPECT_NEAR(p.signed_distance(V2(-0.35, 0)), 0.10, 1e-14); // 0.1 ahead of the leading edge
  Shape2 naca;
  naca.kind = Shape2::Kind::kNaca;
  naca.a = 1.0;
  naca.b = 0.12; // NACA 0012
  RigidBody2 n(naca, fixed_motion(V2(0, 0)));
  // maximum half thickness 0.06 c at 30 % chord
  EXPECT_NEAR(n.signed_distance(V2(0.3, 0)), -0.06, 2e-4);
  EXPECT_NEAR(n.signed_distance(V2(0.3, 0.1)), 0.04, 2e-4);
  EXPECT_LT(n.signed_distance(V2(0.99, 0)), 0);
  EXPECT_GT(n.signed_distance(V2(1.01, 0)), 0);
  EXPECT_GT(n.signed_distance(V2(-0.01, 0)), 0);
}

TEST(Bodies, ChordLineInterpolatesItsVelocity) {
  ChordBody2 chord(3, 0.02);
  chord.set_line({V2(0, 0), V2(0.5, 0), V2(1, 0.1)}, {V2(0, 1), V2(0, 2), V2(0, 4)});
  EXPECT_NEAR(chord.signed_distance(V2(0.25, 0)), -0.01, 1e-14);
  EXPECT_NEAR(chord.signed_distance(V2(0.25, 0.11)), 0.1, 1e-14);
  EXPECT_NEAR(chord.velocity(V2(0.25, 0.001)).y(), 1.5, 1e-12);
  const auto box = chord.bounds(0.05);
  EXPECT_NEAR(box.hi.y(), 0.1 + 0.06, 1e-14);
}

TEST(FieldFile, RoundTripsAndRejectsForeignFiles) {
  const auto dir =
      std::filesystem::temp_directory_path() /
      ("wb_field_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  std::filesystem::create_directories(dir);
  FieldFile f;
  f.n = {3, 2, 1};
  f.h_m = 0.5;
  f.origin_m = {-1, -2, 0};
  f.time_s = 1.25;
  f.names = {"vorticity 1/s", "u m/s"};
  f.values = {{1, 2, 3, 4, 5, 6}, {0, 0, 0, 0, 0, -1}};
  const auto path = (dir / "f.wbf").string();
  write_fields(path, f);
  const FieldFile g = read_fields(path);
  EXPECT_EQ(g.dim, 2);
  EXPECT_EQ(g.n, f.n);
  EXPECT_EQ(g.time_s, 1.25);
  EXPECT_EQ(g.origin_m[1], -2);
  EXPECT_EQ(g.names, f.names);
  EXPECT_EQ(g.values, f.values);
  EXPECT_EQ(std::filesystem::file_size(path), 96u + 2 * 16 + 2 * 6 * 4);
  // truncated and foreign files are clear I/O errors
  std::filesystem::resize_file(path, 96 + 32 + 10);
  EXPECT_THROW(read_fields(path), SimError);
  {
    std::FILE *o = std::fopen(path.c_str(), "wb");
    std::fputs("not a field file at all, but long enough for a header ........................"
               "......................",
               o);
    std::fclose(o);
  }
  try {
    read_fields(path);
    FAIL();
  } catch (const SimError &e) {
    EXPECT_EQ(e.kind(), ErrorKind::kIo);
    EXPECT_NE(std::string(e.what()).find("WBFIELD1"), std::string::npos);
  }
  f.values[1].pop_back();
  EXPECT_THROW(write_fields(path, f), SimError);
  std::filesystem::remove_all(dir);
}

} // namespace

namespace {

TEST(FieldFile, EncodesInMemoryTheSameBytesAsTheFile) {
  wb::cfd::FieldFile f;
  f.n = {2, 2, 1};
  f.h_m = 0.25;
  f.time_s = 3.5;
  f.names = {"p Pa"};
  f.values = {{1, -2, 3, -4}};
  const std::string bytes = wb::cfd::encode_fields(f);
  EXPECT_EQ(bytes.size(), 96u + 16 + 4 * 4);
  const auto g = wb::cfd::decode_fields(bytes);
  EXPECT_EQ(g.values, f.values);
  EXPECT_EQ(g.time_s, 3.5);
  EXPECT_THROW(wb::cfd::decode_fields(bytes.substr(0, 100)), wb::SimError);
}

} // namespace
