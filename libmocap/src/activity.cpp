// The kinematic activity reading (activity.h).
#include "mocap/activity.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "detail/order_stats.h"
#include "mocap/canonical.h"
#include "mocap/error.h"
#include "mocap/fk.h"

namespace mocap {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Reversals of a signal by at least `swing` from its last extreme, over one run of frames.
struct SwingCounter {
  double swing = 0.03;
  int count = 0;
  int dir = 0;  // +1 rising, -1 falling, 0 not known yet
  double lo = 0, hi = 0;
  bool started = false;
  void Reset() { started = false, dir = 0; }
  void Add(double v) {
    if (!started) {
      lo = hi = v;
      started = true;
      return;
    }
    hi = std::max(hi, v);
    lo = std::min(lo, v);
    if (dir >= 0 && hi - v >= swing) {  // fell back from a high
      if (dir > 0) ++count;
      dir = -1;
      lo = v;
    } else if (dir <= 0 && v - lo >= swing) {  // rose from a low
      if (dir < 0) ++count;
      dir = 1;
      hi = v;
    }
  }
};

}  // namespace

std::string ActivityReading::Label() const {
  if (gait != "still") return turn == "straight" ? gait : gait + "-turn-" + turn;
  if (gesture == "none") return "still";
  return gesture + "-" + hands;
}

ActivityReading ReadActivity(const Skeleton& s, const Motion& m, const ActivityOptions& o) {
  using namespace mocap21;
  if (s.num_joints() != kCount)
    throw Error("activity: want the mocap21 skeleton (21 joints), got " +
                std::to_string(s.num_joints()) + " joints; retarget first");
  for (int j = 0; j < kCount; ++j)
    if (s.Find(kNames[j]) != j)
      throw Error("activity: want the mocap21 skeleton, joint " + std::to_string(j) + " is not " +
                  std::string(kNames[j]) + "; retarget first");
  if (m.num_frames < 1) throw Error("activity: the motion has no frames");
  const WorldPose pose = ForwardKinematics(s, m);
  const int n = m.num_frames;
  const double fps = m.fps() > 0 ? m.fps() : 30.0;
  ActivityReading r;

  // Speed: the median horizontal Hips speed.
  std::vector<double> v;
  for (int f = 1; f < n; ++f) {
    Eigen::Vector3d d = pose.position(f, Hips) - pose.position(f - 1, Hips);
    d.y() = 0;
    v.push_back(d.norm() * fps);
  }
  if (!v.empty()) r.speed = detail::UpperMedian(&v);

  // Flight: the lowest foot joint off the floor.
  {
    const int feet[4] = {LeftFoot, LeftToes, RightFoot, RightToes};
    std::vector<double> low(static_cast<std::size_t>(n));
    for (int f = 0; f < n; ++f) {
      double y = 1e300;
      for (int j : feet) y = std::min(y, pose.position(f, j).y());
      low[static_cast<std::size_t>(f)] = y;
    }
    std::vector<double> sorted = low;
    const double floor = detail::LowerQuantile(&sorted, 0.05);  // as FloorHeight, of the feet
    int air = 0;
    for (double y : low) air += y > floor + o.flight_m;
    r.flight = static_cast<double>(air) / n;
  }

  // The hips' left-right line each frame (right upper leg to left, horizontal); the facing
  // direction is it turned a quarter, so its angle changes as the facing does.
  std::vector<Eigen::Vector3d> side(static_cast<std::size_t>(n));
  double angle = 0, turned = 0;
  for (int f = 0; f < n; ++f) {
    Eigen::Vector3d l = pose.position(f, LeftUpperLeg) - pose.position(f, RightUpperLeg);
    l.y() = 0;
    side[static_cast<std::size_t>(f)] = l.norm() > 1e-9 ? Eigen::Vector3d(l / l.norm()) : l;
    // The angle about +Y (counter-clockwise seen from above: +Z towards +X).
    const double a = std::atan2(l.x(), l.z());
    if (f > 0) {
      double d = a - angle;
      while (d > kPi) d -= 2 * kPi;
      while (d < -kPi) d += 2 * kPi;
      turned += d;
    }
    angle = a;
  }
  r.turn_deg = turned * 180.0 / kPi;

  // Hands.
  const int hand[2] = {LeftHand, RightHand}, elbow[2] = {LeftLowerArm, RightLowerArm},
            shoulder[2] = {LeftUpperArm, RightUpperArm};
  for (std::size_t h = 0; h < 2; ++h) {
    SwingCounter c;
    c.swing = o.swing_m;
    double top = -1e300;
    for (int f = 0; f < n; ++f) {
      const double above = pose.position(f, hand[h]).y() - pose.position(f, shoulder[h]).y();
      top = std::max(top, above);
      if (above < -o.up_m) {
        c.Reset();
        continue;
      }
      c.Add((pose.position(f, hand[h]) - pose.position(f, elbow[h]))
                .dot(side[static_cast<std::size_t>(f)]));
    }
    r.hand_top[h] = top;
    r.swings[h] = c.count;
    r.hand_up[h] = top >= -o.up_m;
  }

  if (r.speed > o.moving_m_per_s) {
    r.gait = r.flight >= o.run_flight || r.speed > o.run_m_per_s ? "run" : "walk";
    r.turn = r.turn_deg > o.turn_deg ? "left" : r.turn_deg < -o.turn_deg ? "right" : "straight";
    r.gesture = r.hands = "";
  } else {
    r.gait = "still";
    const bool l = r.hand_up[0], rt = r.hand_up[1];
    r.hands = l && rt ? "both" : l ? "left" : rt ? "right" : "none";
    bool wave = false;
    for (std::size_t h = 0; h < 2; ++h) wave |= r.hand_up[h] && r.swings[h] >= o.wave_swings;
    r.gesture = !l && !rt ? "none" : wave ? "wave" : "raise";
  }
  return r;
}

}  // namespace mocap
