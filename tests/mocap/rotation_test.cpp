// Euler orders against hand-built matrices; QuatToEuler round trips, continuity, gimbal lock.
#include "mocap/rotation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mocap/error.h"
#include "support/test_support.h"

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using mocap::EulerOrder;
using mocap::kPi;

// Elementary rotations written out (column vectors, right-handed).
Matrix3d Rx(double a) {
  Matrix3d m;
  m << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return m;
}
Matrix3d Ry(double a) {
  Matrix3d m;
  m << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return m;
}
Matrix3d Rz(double a) {
  Matrix3d m;
  m << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return m;
}
Matrix3d R(char axis, double a) { return axis == 'X' ? Rx(a) : axis == 'Y' ? Ry(a) : Rz(a); }

const char* kOrders[] = {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"};

TEST(Rotation, ParseAndName) {
  for (const char* o : kOrders) EXPECT_EQ(EulerOrder::Parse(o).Name(), o);
  EXPECT_EQ(EulerOrder::Parse("zxy").Name(), "ZXY");
  EXPECT_THROW(EulerOrder::Parse("XXY"), mocap::UsageError);
  EXPECT_THROW(EulerOrder::Parse("XY"), mocap::UsageError);
  EXPECT_THROW(EulerOrder::Parse("XYW"), mocap::UsageError);
  EXPECT_EQ(EulerOrder().Name(), "ZXY");
}

TEST(Rotation, EveryOrderMatchesHandBuiltMatrices) {
  const Vector3d a(0.3, -1.1, 2.4);
  for (const char* o : kOrders) {
    SCOPED_TRACE(o);
    const Matrix3d expect = R(o[0], a[0]) * R(o[1], a[1]) * R(o[2], a[2]);
    const Matrix3d got = mocap::EulerToQuat(a, EulerOrder::Parse(o)).toRotationMatrix();
    EXPECT_LT((got - expect).cwiseAbs().maxCoeff(), 1e-12);
  }
  // The documented example: ZXY is Rz * Rx * Ry.
  const Matrix3d zxy = mocap::EulerToQuat(a, EulerOrder::Parse("ZXY")).toRotationMatrix();
  EXPECT_LT((zxy - Rz(0.3) * Rx(-1.1) * Ry(2.4)).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Rotation, QuatToEulerRoundTripsEveryOrder) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> full(-kPi + 1e-3, kPi - 1e-3);
  std::uniform_real_distribution<double> half(-kPi / 2 + 1e-3, kPi / 2 - 1e-3);
  for (const char* o : kOrders) {
    SCOPED_TRACE(o);
    const EulerOrder order = EulerOrder::Parse(o);
    for (int i = 0; i < 500; ++i) {
      const Vector3d a(full(rng), half(rng), full(rng));
      const Vector3d back = mocap::QuatToEuler(mocap::EulerToQuat(a, order), order);
      // Middle angle in (-pi/2, pi/2): the principal solution is unique.
      EXPECT_VEC_NEAR(back, a, 1e-9);
    }
  }
}

TEST(Rotation, NearPicksTheContinuousSolution) {
  // A joint spinning about its first axis through +-180 degrees and beyond: angles keep
  // growing instead of jumping by 360.
  for (const char* o : kOrders) {
    SCOPED_TRACE(o);
    const EulerOrder order = EulerOrder::Parse(o);
    Vector3d prev(0, 0.2, 0);
    for (int f = 0; f <= 200; ++f) {
      const Vector3d a(f * 0.05, 0.2, -0.1 * f * 0.05);  // up to 10 rad on the first axis
      const Eigen::Quaterniond q = mocap::EulerToQuat(a, order);
      const Vector3d e = mocap::QuatToEuler(q, order, prev);
      EXPECT_QUAT_NEAR(mocap::EulerToQuat(e, order), q, 1e-7);
      EXPECT_LT((e - prev).cwiseAbs().maxCoeff(), 0.06) << "frame " << f;
      prev = e;
    }
    EXPECT_NEAR(prev[0], 10.0, 1e-9);
  }
  // Near the other solution (a + pi, pi - b, c + pi), that one is chosen.
  const EulerOrder zxy = EulerOrder::Parse("ZXY");
  const Vector3d a(0.1, 0.2, 0.3);
  const Vector3d other(0.1 + kPi, kPi - 0.2, 0.3 + kPi);
  const Vector3d e = mocap::QuatToEuler(mocap::EulerToQuat(a, zxy), zxy, other);
  EXPECT_VEC_NEAR(e, other, 1e-9);
  // And with a 2*pi shift on one angle.
  const Vector3d shifted(0.1 - 2 * kPi, 0.2, 0.3 + 4 * kPi);
  EXPECT_VEC_NEAR(mocap::QuatToEuler(mocap::EulerToQuat(a, zxy), zxy, shifted), shifted, 1e-9);
}

TEST(Rotation, GimbalLockStillReproducesTheRotation) {
  for (const char* o : kOrders) {
    SCOPED_TRACE(o);
    const EulerOrder order = EulerOrder::Parse(o);
    for (double b : {kPi / 2, -kPi / 2}) {
      const Vector3d a(0.7, b, -0.4);
      const Eigen::Quaterniond q = mocap::EulerToQuat(a, order);
      const Vector3d e = mocap::QuatToEuler(q, order);
      EXPECT_TRUE(std::isfinite(e.sum()));
      EXPECT_NEAR(std::abs(e[1]), kPi / 2, 1e-6);
      EXPECT_QUAT_NEAR(mocap::EulerToQuat(e, order), q, 1e-6);
      const Vector3d n = mocap::QuatToEuler(q, order, a);
      EXPECT_QUAT_NEAR(mocap::EulerToQuat(n, order), q, 1e-6);
    }
  }
}

}  // namespace
