#include "mocap/ops.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "detail/order_stats.h"
#include "mocap/error.h"
#include "mocap/fk.h"

namespace mocap {
namespace {

// Reflection across the X = 0 plane, applied to a rotation: M R M with M = diag(-1, 1, 1).
Eigen::Quaterniond Reflect(const Eigen::Quaterniond& q) {
  return Eigen::Quaterniond(q.w(), q.x(), -q.y(), -q.z());
}
Eigen::Vector3d Reflect(const Eigen::Vector3d& v) { return Eigen::Vector3d(-v.x(), v.y(), v.z()); }

bool EndsWith(const std::string& s, const std::string& p) {
  return s.size() >= p.size() && s.compare(s.size() - p.size(), p.size(), p) == 0;
}

// Candidate partner names of `name` (each swap of one left/right affix).
std::vector<std::string> PartnerCandidates(const std::string& name) {
  std::vector<std::string> out;
  const std::pair<const char*, const char*> words[] = {
      {"Left", "Right"}, {"left", "right"}, {"LEFT", "RIGHT"}};
  for (const auto& [a, b] : words) {
    for (const auto& [x, y] : {std::pair<std::string, std::string>(a, b), {b, a}}) {
      const auto pos = name.find(x);
      if (pos != std::string::npos)
        out.push_back(name.substr(0, pos) + y + name.substr(pos + x.size()));
    }
  }
  for (const auto& [x, y] : {std::pair<std::string, std::string>("_L", "_R"),
                             {"_R", "_L"},
                             {"_l", "_r"},
                             {"_r", "_l"},
                             {".L", ".R"},
                             {".R", ".L"},
                             {".l", ".r"},
                             {".r", ".l"}}) {
    if (EndsWith(name, x)) out.push_back(name.substr(0, name.size() - x.size()) + y);
    const auto pos = name.find(x + "_");
    if (pos != std::string::npos)
      out.push_back(name.substr(0, pos) + y + name.substr(pos + x.size()));
  }
  // Prefix after an optional namespace such as "mixamorig:": L/R before an upper-case letter
  // (LHipJoint), l/r before a lower-case letter (lhand).
  const auto colon = name.rfind(':');
  const std::size_t start = colon == std::string::npos ? 0 : colon + 1;
  if (name.size() > start + 1) {
    const char c = name[start];
    const char next = name[start + 1];
    const std::string head = name.substr(0, start);
    const std::string tail = name.substr(start + 1);
    if ((c == 'L' || c == 'R') && std::isupper(static_cast<unsigned char>(next)))
      out.push_back(head + (c == 'L' ? "R" : "L") + tail);
    if ((c == 'l' || c == 'r') && std::islower(static_cast<unsigned char>(next)))
      out.push_back(head + (c == 'l' ? "r" : "l") + tail);
  }
  return out;
}

bool IsLeftName(const std::string& n) {
  if (n.find("Left") != std::string::npos || n.find("left") != std::string::npos) return true;
  if (EndsWith(n, "_L") || EndsWith(n, "_l") || EndsWith(n, ".L")) return true;
  const auto colon = n.rfind(':');
  const std::size_t start = colon == std::string::npos ? 0 : colon + 1;
  return start < n.size() && (n[start] == 'L' || n[start] == 'l');
}

}  // namespace

bool SameFrameRate(double frame_time, double fps) {
  return std::abs(frame_time * fps - 1.0) <= 1e-4;
}

Motion Resample(const Motion& motion, double fps) {
  if (!(fps > 0) || !std::isfinite(fps)) throw UsageError("resample: fps must be positive");
  if (motion.num_frames <= 0) throw UsageError("resample: empty motion");
  // The motion's own rate: the identity, not a re-interpolation of every frame.
  if (SameFrameRate(motion.frame_time, fps)) return motion;
  const double duration = motion.num_frames * motion.frame_time;
  // Frame times are often written rounded (0.0333333): allow for that relative error.
  const int n = std::max(1, static_cast<int>(std::floor(duration * fps * (1 + 1e-5) + 1e-9)));
  Motion out = Motion::Zero(n, motion.num_joints, 1.0 / fps);
  const int last = motion.num_frames - 1;
  for (int i = 0; i < n; ++i) {
    const double t = motion.frame_time > 0 ? (i / fps) / motion.frame_time : 0.0;
    int f0 = std::min(last, static_cast<int>(std::floor(t + 1e-9)));
    double u = t - f0;
    if (f0 >= last) {
      f0 = last;
      u = 0;
    }
    if (u < 1e-9) u = 0;
    const int f1 = std::min(last, f0 + 1);
    for (int j = 0; j < motion.num_joints; ++j) {
      const auto& q0 = motion.rotation(f0, j);
      const auto& q1 = motion.rotation(f1, j);
      out.rotation(i, j) = u == 0 ? q0 : q0.slerp(u, q1).normalized();
      out.translation(i, j) =
          u == 0 ? motion.translation(f0, j)
                 : ((1 - u) * motion.translation(f0, j) + u * motion.translation(f1, j)).eval();
    }
  }
  return out;
}

Motion Retime(const Motion& motion, double factor) {
  if (!(factor > 0) || !std::isfinite(factor)) throw UsageError("retime: factor must be > 0");
  if (motion.num_frames <= 0) throw UsageError("retime: empty motion");
  if (factor == 1.0 || !(motion.frame_time > 0)) return motion;
  Motion out = Resample(motion, factor / motion.frame_time);
  out.frame_time = motion.frame_time;
  return out;
}

Motion Cut(const Motion& motion, int first, int count) {
  if (count < 0) count = motion.num_frames - first;
  if (first < 0 || count <= 0 || first + count > motion.num_frames)
    throw UsageError("cut: frames " + std::to_string(first) + "+" + std::to_string(count) +
                     " outside 0.." + std::to_string(motion.num_frames));
  Motion out = Motion::Zero(count, motion.num_joints, motion.frame_time);
  const auto b = motion.Index(first, 0);
  const auto e = motion.Index(first + count, 0);
  std::copy(motion.rotations.begin() + b, motion.rotations.begin() + e, out.rotations.begin());
  std::copy(motion.translations.begin() + b, motion.translations.begin() + e,
            out.translations.begin());
  return out;
}

std::vector<int> MirrorPartners(const Skeleton& skeleton) {
  std::vector<int> out(skeleton.num_joints());
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    out[j] = j;
    for (const auto& c : PartnerCandidates(skeleton.names[j])) {
      const int k = skeleton.Find(c);
      if (k >= 0) {
        out[j] = k;
        break;
      }
    }
  }
  // Keep only symmetric pairs so that mirroring twice is the identity.
  for (int j = 0; j < skeleton.num_joints(); ++j)
    if (out[out[j]] != j) out[j] = j;
  return out;
}

void Mirror(const Skeleton& skeleton, const Motion& motion, Skeleton* out_skeleton,
            Motion* out_motion) {
  if (motion.num_joints != skeleton.num_joints())
    throw Error("mirror: motion and skeleton joint counts differ");
  const auto partner = MirrorPartners(skeleton);
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    const int p = skeleton.parents[j];
    const int pp = skeleton.parents[partner[j]];
    if ((p < 0) != (pp < 0) || (p >= 0 && partner[p] != pp))
      throw SkeletonError(j, "mirror: joints " + skeleton.names[j] + " and " +
                                 skeleton.names[partner[j]] +
                                 " have parents that are not partners");
  }
  Skeleton s = skeleton;
  for (int j = 0; j < skeleton.num_joints(); ++j)
    s.offsets[j] = Reflect(skeleton.offsets[partner[j]]);
  Motion m = motion;
  for (int f = 0; f < motion.num_frames; ++f)
    for (int j = 0; j < motion.num_joints; ++j) {
      m.rotation(f, j) = Reflect(motion.rotation(f, partner[j]));
      m.translation(f, j) = Reflect(motion.translation(f, partner[j]));
    }
  if (out_skeleton) *out_skeleton = std::move(s);
  if (out_motion) *out_motion = std::move(m);
}

Motion Mirror(const Skeleton& skeleton, const Motion& motion) {
  Motion m;
  Mirror(skeleton, motion, nullptr, &m);
  return m;
}

Motion RootToOrigin(const Skeleton& skeleton, const Motion& motion, int frame) {
  if (frame < 0 || frame >= motion.num_frames) throw UsageError("root-to-origin: bad frame");
  if (motion.num_joints != skeleton.num_joints())
    throw Error("root-to-origin: motion and skeleton joint counts differ");
  std::vector<Eigen::Vector3d> pos(skeleton.num_joints());
  std::vector<Eigen::Quaterniond> rot(skeleton.num_joints());
  ForwardKinematicsFrame(skeleton, motion, frame, pos.data(), rot.data());
  // Hips: the first joint with a left/right pair among its children (the root when the root
  // is a plain offset like Bandai-Namco's joint_Root).
  const auto partner = MirrorPartners(skeleton);
  int hips = -1, left = -1, right = -1;
  for (int j = 0; j < skeleton.num_joints() && hips < 0; ++j)
    for (int c = j + 1; c < skeleton.num_joints(); ++c)
      if (skeleton.parents[c] == j && partner[c] != c) {
        const bool is_left = IsLeftName(skeleton.names[c]);
        if (is_left) {
          hips = j;
          left = c;
          right = partner[c];
          break;
        }
      }
  Eigen::Vector3d facing;
  Eigen::Vector3d centre;
  if (hips >= 0) {
    const Eigen::Vector3d across = pos[left] - pos[right];
    facing = Eigen::Vector3d(-across.z(), 0, across.x());
    centre = pos[hips];
  } else {
    facing = rot[0] * Eigen::Vector3d::UnitZ();
    facing.y() = 0;
    centre = pos[0];
  }
  const double heading = facing.norm() > 1e-12 ? std::atan2(facing.x(), facing.z()) : 0.0;
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(-heading, Eigen::Vector3d::UnitY()));
  const Eigen::Vector3d shift(centre.x(), 0, centre.z());
  Motion out = motion;
  for (int f = 0; f < motion.num_frames; ++f)
    for (int j = 0; j < motion.num_joints; ++j) {
      if (skeleton.parents[j] >= 0) continue;
      out.rotation(f, j) = (turn * motion.rotation(f, j)).normalized();
      out.translation(f, j) = turn * (motion.translation(f, j) - shift);
    }
  return out;
}

double FloorHeight(const Skeleton& skeleton, const Motion& motion, double quantile) {
  if (motion.num_frames <= 0) throw UsageError("floor: empty motion");
  if (motion.num_joints != skeleton.num_joints())
    throw Error("floor: motion and skeleton joint counts differ");
  std::vector<Eigen::Vector3d> pos(skeleton.num_joints());
  std::vector<Eigen::Quaterniond> rot(skeleton.num_joints());
  std::vector<double> lows(motion.num_frames);
  for (int f = 0; f < motion.num_frames; ++f) {
    ForwardKinematicsFrame(skeleton, motion, f, pos.data(), rot.data());
    double low = pos[0].y();
    for (const auto& p : pos) low = std::min(low, p.y());
    lows[f] = low;
  }
  return detail::LowerQuantile(&lows, quantile);
}

double FigureHeight(const WorldPose& pose, const Eigen::Vector3d& up) {
  if (pose.num_frames <= 0 || pose.num_joints <= 0) return 0.0;
  if (pose.positions.size() !=
      static_cast<std::size_t>(pose.num_frames) * static_cast<std::size_t>(pose.num_joints))
    throw Error("height: world pose arrays do not match its frame and joint counts");
  std::vector<double> extents(static_cast<std::size_t>(pose.num_frames));
  const Eigen::Vector3d* p = pose.positions.data();
  for (int f = 0; f < pose.num_frames; ++f) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (int j = 0; j < pose.num_joints; ++j, ++p) {
      const double h = p->dot(up);
      lo = std::min(lo, h);
      hi = std::max(hi, h);
    }
    extents[f] = hi - lo;
  }
  return detail::UpperMedian(&extents);
}

double FigureHeight(const Skeleton& skeleton, const Motion& motion, const Eigen::Vector3d& up) {
  if (motion.num_frames <= 0) return 0.0;
  return FigureHeight(ForwardKinematics(skeleton, motion), up);
}

LengthUnit GuessLengthUnit(double h) {
  if (h >= 0.5 && h < 3) return {"m", 1.0};
  if (h >= 15 && h < 40) return {"cmu", 0.0254 / 0.45};
  if (h >= 40 && h < 100) return {"in", 0.0254};
  if (h >= 100 && h < 300) return {"cm", 0.01};
  if (h >= 500 && h < 3000) return {"mm", 0.001};
  return {"unknown", 0.0};
}

}  // namespace mocap
