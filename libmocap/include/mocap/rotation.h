// Rotations: Euler orders, conversions, and continuity helpers.
//
// Convention (docs/conventions.md): an Euler order names the axes in the order the BVH channels
// list them, and the rotation is the product of elementary rotations in that same order:
// for "ZXY" (channels Zrotation Xrotation Yrotation), R = Rz(a) * Rx(b) * Ry(c), angles in the
// listed order. Vectors are columns, R maps child-frame vectors into the parent frame.
// Angles in this header are radians unless a name says Deg.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <string_view>

namespace mocap {

enum class Axis : int { X = 0, Y = 1, Z = 2 };

// Three axes in the order they are applied (left to right in the product).
struct EulerOrder {
  std::array<Axis, 3> axes{Axis::Z, Axis::X, Axis::Y};
  // "ZXY" and the like; throws mocap::UsageError on anything else (all six Tait-Bryan orders).
  static EulerOrder Parse(std::string_view name);
  std::string Name() const;
  bool operator==(const EulerOrder& o) const { return axes == o.axes; }
};

// R = R_axes[0](a[0]) * R_axes[1](a[1]) * R_axes[2](a[2]).
Eigen::Quaterniond EulerToQuat(const Eigen::Vector3d& angles, const EulerOrder& order);
// Inverse of EulerToQuat; when `near` is given, the solution (of the two, plus 2*pi shifts)
// closest to it is returned, so angles change without jumps between frames.
Eigen::Vector3d QuatToEuler(const Eigen::Quaterniond& q, const EulerOrder& order);
Eigen::Vector3d QuatToEuler(const Eigen::Quaterniond& q, const EulerOrder& order,
                            const Eigen::Vector3d& near);

// The rotation nearest to a 3x3 matrix (its polar part, by SVD; a reflection is turned into
// the nearest rotation): Kabsch's answer for a sum of outer products, and the rotation of a
// transform whose linear part carries scale or rounding.
Eigen::Quaterniond NearestRotation(const Eigen::Matrix3d& m);

constexpr double kPi = 3.14159265358979323846;
constexpr double DegToRad(double d) { return d * (kPi / 180.0); }
constexpr double RadToDeg(double r) { return r * (180.0 / kPi); }

}  // namespace mocap
