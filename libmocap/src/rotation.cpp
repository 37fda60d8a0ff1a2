#include "mocap/rotation.h"

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <string>

#include "mocap/error.h"

namespace mocap {

EulerOrder EulerOrder::Parse(std::string_view name) {
  if (name.size() != 3)
    throw UsageError("Euler order must be three letters, got '" + std::string(name) + "'");
  EulerOrder o;
  bool seen[3] = {false, false, false};
  for (int i = 0; i < 3; ++i) {
    char c = name[i];
    if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
    if (c < 'X' || c > 'Z')
      throw UsageError("Euler order letters are X, Y, Z: '" + std::string(name) + "'");
    const int a = c - 'X';
    if (seen[a]) throw UsageError("Euler order repeats an axis: '" + std::string(name) + "'");
    seen[a] = true;
    o.axes[i] = static_cast<Axis>(a);
  }
  return o;
}

std::string EulerOrder::Name() const {
  std::string s;
  for (Axis a : axes) s += static_cast<char>('X' + static_cast<int>(a));
  return s;
}

static Eigen::Vector3d Unit(Axis a) { return Eigen::Vector3d::Unit(static_cast<int>(a)); }

Eigen::Quaterniond EulerToQuat(const Eigen::Vector3d& angles, const EulerOrder& order) {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (int i = 0; i < 3; ++i)
    q = q * Eigen::Quaterniond(Eigen::AngleAxisd(angles[i], Unit(order.axes[i])));
  return q.normalized();
}

// Decomposition of R = R_i(a) R_j(b) R_k(c) for distinct axes (i, j, k). With parity
// s = +1 for cyclic (XYZ, YZX, ZXY) and -1 otherwise:
//   b = asin(s * R(i, k)), a = atan2(-s * R(j, k), R(k, k)), c = atan2(-s * R(i, j), R(i, i)).
// At gimbal lock (|R(i,k)| ~ 1) c is set to 0 and a absorbs the rest.
static Eigen::Vector3d Decompose(const Eigen::Matrix3d& R, const EulerOrder& order) {
  const int i = static_cast<int>(order.axes[0]);
  const int j = static_cast<int>(order.axes[1]);
  const int k = static_cast<int>(order.axes[2]);
  const double s = ((j - i + 3) % 3 == 1) ? 1.0 : -1.0;
  const double sb = std::clamp(s * R(i, k), -1.0, 1.0);
  Eigen::Vector3d e;
  e[1] = std::asin(sb);
  if (std::abs(sb) < 1.0 - 1e-12) {
    e[0] = std::atan2(-s * R(j, k), R(k, k));
    e[2] = std::atan2(-s * R(i, j), R(i, i));
  } else {
    // Gimbal lock: only a + s*sb*c is determined; put it all in a.
    e[2] = 0.0;
    e[0] = std::atan2(s * R(k, j), R(j, j));
  }
  return e;
}

Eigen::Vector3d QuatToEuler(const Eigen::Quaterniond& q, const EulerOrder& order) {
  return Decompose(q.normalized().toRotationMatrix(), order);
}

static double Wrap(double a, double near) {
  const double two_pi = 2.0 * kPi;
  return a + two_pi * std::round((near - a) / two_pi);
}

Eigen::Vector3d QuatToEuler(const Eigen::Quaterniond& q, const EulerOrder& order,
                            const Eigen::Vector3d& near) {
  const Eigen::Vector3d e1 = QuatToEuler(q, order);
  // The other solution of the same rotation: (a + pi, pi - b, c + pi).
  Eigen::Vector3d e2(e1[0] + kPi, kPi - e1[1], e1[2] + kPi);
  Eigen::Vector3d best;
  double best_d = 1e300;
  for (const Eigen::Vector3d& e : {e1, e2}) {
    Eigen::Vector3d w(Wrap(e[0], near[0]), Wrap(e[1], near[1]), Wrap(e[2], near[2]));
    const double d = (w - near).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = w;
    }
  }
  return best;
}

Eigen::Quaterniond NearestRotation(const Eigen::Matrix3d& m) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return Eigen::Quaterniond(svd.matrixU() * d * svd.matrixV().transpose()).normalized();
}

}  // namespace mocap
