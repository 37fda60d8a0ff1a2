#include "mocap/retarget.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "detail/pose_cache.h"
#include "mocap/canonical.h"
#include "mocap/error.h"
#include "mocap/fk.h"
#include "mocap/ik.h"
#include "mocap/io.h"
#include "mocap/ops.h"
#include "mocap/rotation.h"

namespace mocap {
namespace {

// A preset: the source name of each mocap21 joint, and a joint whose presence tells this
// preset apart from others that share most names.
struct Preset {
  const char* name;
  const char* signature;
  std::array<const char*, mocap21::kCount> joints;
};

// clang-format off
const Preset kPresets[] = {
    {"bandai-namco", "joint_Root",
     {"Hips", "Spine", "Chest", "Neck", "Head",
      "Shoulder_L", "UpperArm_L", "LowerArm_L", "Hand_L",
      "Shoulder_R", "UpperArm_R", "LowerArm_R", "Hand_R",
      "UpperLeg_L", "LowerLeg_L", "Foot_L", "Toes_L",
      "UpperLeg_R", "LowerLeg_R", "Foot_R", "Toes_R"}},
    {"mixamo", "Spine2",
     {"Hips", "Spine", "Spine2", "Neck", "Head",
      "LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand",
      "RightShoulder", "RightArm", "RightForeArm", "RightHand",
      "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase",
      "RightUpLeg", "RightLeg", "RightFoot", "RightToeBase"}},
    {"cmu", "LFingers",
     {"Hips", "Spine", "Spine1", "Neck", "Head",
      "LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand",
      "RightShoulder", "RightArm", "RightForeArm", "RightHand",
      "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase",
      "RightUpLeg", "RightLeg", "RightFoot", "RightToeBase"}},
    {"xia", "LeftHandIndex1",
     {"Hips", "Spine", "Spine1", "Neck", "Head",
      "LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand",
      "RightShoulder", "RightArm", "RightForeArm", "RightHand",
      "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase",
      "RightUpLeg", "RightLeg", "RightFoot", "RightToeBase"}},
    {"zzzark", "Neck1",
     {"Hips", "Spine", "Spine1", "Neck1", "Head",
      "LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand",
      "RightShoulder", "RightArm", "RightForeArm", "RightHand",
      "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase",
      "RightUpLeg", "RightLeg", "RightFoot", "RightToeBase"}},
    {"xsens-mvn", "Chest4",
     {"Hips", "Chest2", "Chest4", "Neck", "Head",
      "LeftCollar", "LeftShoulder", "LeftElbow", "LeftWrist",
      "RightCollar", "RightShoulder", "RightElbow", "RightWrist",
      "LeftHip", "LeftKnee", "LeftAnkle", "LeftToe",
      "RightHip", "RightKnee", "RightAnkle", "RightToe"}},
    {"cmu-3dsmax", "lowerneck",
     {"Hips", "Chest", "Chest2", "Neck", "Head",
      "LeftCollar", "LeftShoulder", "LeftElbow", "LeftWrist",
      "RightCollar", "RightShoulder", "RightElbow", "RightWrist",
      "LeftHip", "LeftKnee", "LeftAnkle", "LeftToe",
      "RightHip", "RightKnee", "RightAnkle", "RightToe"}},
    {"mocap21", "LeftUpperLeg",
     {"Hips", "Spine", "Chest", "Neck", "Head",
      "LeftShoulder", "LeftUpperArm", "LeftLowerArm", "LeftHand",
      "RightShoulder", "RightUpperArm", "RightLowerArm", "RightHand",
      "LeftUpperLeg", "LeftLowerLeg", "LeftFoot", "LeftToes",
      "RightUpperLeg", "RightLowerLeg", "RightFoot", "RightToes"}},
};
// mvn23 joint <- mocap21 joint (-1: in between, unmapped unless the source is MVN itself).
constexpr std::array<int, mvn23::kCount> kMvnFromMocap21 = {
    mocap21::Hips, mocap21::Spine, -1, -1, mocap21::Chest, mocap21::Neck, mocap21::Head,
    mocap21::RightShoulder, mocap21::RightUpperArm, mocap21::RightLowerArm, mocap21::RightHand,
    mocap21::LeftShoulder, mocap21::LeftUpperArm, mocap21::LeftLowerArm, mocap21::LeftHand,
    mocap21::RightUpperLeg, mocap21::RightLowerLeg, mocap21::RightFoot, mocap21::RightToes,
    mocap21::LeftUpperLeg, mocap21::LeftLowerLeg, mocap21::LeftFoot, mocap21::LeftToes};
// clang-format on

// Namespace prefix such as "mixamorig:" or "mixamorig5:" found on the source's Hips.
std::string DetectPrefix(const Skeleton& s) {
  for (const auto& n : s.names) {
    const auto colon = n.rfind(':');
    if (colon != std::string::npos && n.compare(colon + 1, std::string::npos, "Hips") == 0)
      return n.substr(0, colon + 1);
  }
  return "";
}

JointMap FromPreset(const Preset& p, const std::string& prefix, RetargetTarget target) {
  JointMap m;
  m.target = target;
  m.preset = p.name;
  if (target == RetargetTarget::Mocap21) {
    for (const char* j : p.joints) m.source.push_back(prefix + j);
  } else if (std::string(p.name) == "xsens-mvn") {
    for (auto j : mvn23::kNames) m.source.push_back(prefix + std::string(j));
  } else {
    for (int k : kMvnFromMocap21) m.source.push_back(k < 0 ? "" : prefix + p.joints[k]);
  }
  return m;
}

// Unmapped target joints that are not "in between" (a mapped ancestor above, and a mapped
// joint below along a chain of single children).
std::vector<std::string> MissingJoints(const JointMap& map, const Skeleton& source,
                                       const Skeleton& target) {
  std::vector<std::string> out;
  const int n = target.num_joints();
  std::vector<bool> mapped(n);
  for (int t = 0; t < n; ++t)
    mapped[t] = static_cast<int>(map.source.size()) > t && !map.source[t].empty() &&
                source.Find(map.source[t]) >= 0;
  for (int t = 0; t < n; ++t) {
    if (mapped[t]) continue;
    bool ok = false;
    int a = target.parents[t];
    while (a >= 0 && !mapped[a]) a = target.parents[a];
    if (a >= 0) {
      int d = t;
      while (true) {
        const auto ch = target.Children(d);
        if (ch.size() != 1) break;
        d = ch[0];
        if (mapped[d]) {
          ok = true;
          break;
        }
      }
    }
    if (!ok) out.push_back(target.names[t]);
  }
  return out;
}

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

std::string AxisName(const Eigen::Vector3d& a) {
  const char* names[] = {"X", "Y", "Z"};
  int k = 0;
  a.cwiseAbs().maxCoeff(&k);
  return std::string(a[k] < 0 ? "-" : "+") + names[k];
}

// Index of a target joint by name (both canonical skeletons name their key joints alike).
struct KeyJoints {
  int hips, head, left_upper_leg, right_upper_leg, left_lower_leg, right_lower_leg, left_foot,
      right_foot;
};
KeyJoints Keys(RetargetTarget t) {
  if (t == RetargetTarget::Mocap21)
    return {mocap21::Hips,          mocap21::Head,         mocap21::LeftUpperLeg,
            mocap21::RightUpperLeg, mocap21::LeftLowerLeg, mocap21::RightLowerLeg,
            mocap21::LeftFoot,      mocap21::RightFoot};
  return {0, 6, 19, 15, 20, 16, 21, 17};
}

}  // namespace

std::string_view RetargetTargetName(RetargetTarget t) {
  return t == RetargetTarget::Mocap21 ? "mocap21" : "mvn23";
}

RetargetTarget ParseRetargetTarget(std::string_view name) {
  if (name == "mocap21") return RetargetTarget::Mocap21;
  if (name == "mvn23") return RetargetTarget::Mvn23;
  throw UsageError("unknown target skeleton '" + std::string(name) + "' (mocap21, mvn23)");
}

Skeleton TargetSkeleton(RetargetTarget t) {
  return t == RetargetTarget::Mocap21 ? Mocap21Skeleton() : Mvn23Skeleton();
}

std::vector<std::string> JointMapPresetNames() {
  std::vector<std::string> out;
  for (const auto& p : kPresets) out.emplace_back(p.name);
  return out;
}

JointMap PresetJointMap(std::string_view preset, const Skeleton& source, RetargetTarget target) {
  for (const auto& p : kPresets)
    if (preset == p.name) {
      JointMap m = FromPreset(p, DetectPrefix(source), target);
      CheckJointMap(m, source);
      return m;
    }
  throw UsageError("unknown joint map preset '" + std::string(preset) + "' (" +
                   Join(JointMapPresetNames()) + ")");
}

JointMap DetectJointMap(const Skeleton& source, RetargetTarget target) {
  const std::string prefix = DetectPrefix(source);
  const Skeleton tgt = TargetSkeleton(target);
  int best = -1, best_score = -1;
  std::vector<std::string> best_missing;
  for (int i = 0; i < static_cast<int>(std::size(kPresets)); ++i) {
    const JointMap m = FromPreset(kPresets[i], prefix, target);
    const auto missing = MissingJoints(m, source, tgt);
    int found = 0;
    for (const auto& s : m.source) found += !s.empty() && source.Find(s) >= 0;
    const int score = (missing.empty() ? 1000 : 0) + 2 * found +
                      (source.Find(prefix + kPresets[i].signature) >= 0 ? 1 : 0);
    if (score > best_score) {
      best_score = score;
      best = i;
      best_missing = missing;
    }
  }
  if (!best_missing.empty())
    throw Error("no joint map fits this skeleton: the closest preset (" +
                std::string(kPresets[best].name) + ") leaves " +
                std::string(RetargetTargetName(target)) +
                " joints unmapped: " + Join(best_missing) + "; give a map file (--map)");
  return FromPreset(kPresets[best], prefix, target);
}

JointMap ParseJointMap(std::string_view text, std::string_view source_name) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::parse_error& e) {
    std::size_t line = 1, col = 1;
    for (std::size_t i = 0; i + 1 < e.byte && i < text.size(); ++i) {
      if (text[i] == '\n') {
        ++line;
        col = 1;
      } else {
        ++col;
      }
    }
    throw ParseError(std::string(source_name), line, col, "invalid JSON in joint map");
  }
  auto fail = [&](const std::string& msg) {
    throw ParseError(std::string(source_name), 1, 1, msg);
  };
  if (!j.is_object() || !j.contains("joints") || !j["joints"].is_object())
    fail("joint map must be an object with a \"joints\" object");
  JointMap m;
  m.preset = "file:" + std::string(source_name);
  if (j.contains("target")) {
    if (!j["target"].is_string()) fail("\"target\" must be a string");
    try {
      m.target = ParseRetargetTarget(j["target"].get<std::string>());
    } catch (const UsageError& e) {
      fail(e.what());
    }
  }
  const Skeleton tgt = TargetSkeleton(m.target);
  m.source.assign(tgt.num_joints(), "");
  for (const auto& [key, value] : j["joints"].items()) {
    const int t = tgt.Find(key);
    if (t < 0)
      fail("\"" + key + "\" is not a " + std::string(RetargetTargetName(m.target)) + " joint");
    if (!value.is_string()) fail("the source joint of \"" + key + "\" must be a string");
    m.source[t] = value.get<std::string>();
  }
  return m;
}

JointMap LoadJointMap(const std::string& path) {
  return ParseJointMap(ReadFileToString(path), path);
}

void CheckJointMap(const JointMap& map, const Skeleton& source) {
  const Skeleton tgt = TargetSkeleton(map.target);
  if (static_cast<int>(map.source.size()) != tgt.num_joints())
    throw Error("joint map has " + std::to_string(map.source.size()) + " entries, " +
                std::string(RetargetTargetName(map.target)) + " has " +
                std::to_string(tgt.num_joints()));
  std::vector<std::string> unknown;
  for (const auto& s : map.source)
    if (!s.empty() && source.Find(s) < 0) unknown.push_back(s);
  if (!unknown.empty())
    throw Error("joint map names source joints the skeleton does not have: " + Join(unknown));
  const auto missing = MissingJoints(map, source, tgt);
  if (!missing.empty())
    throw Error("joint map leaves " + std::string(RetargetTargetName(map.target)) +
                " joints unmapped: " + Join(missing));
}

std::string GuessUnits(double h) {
  if (h >= 0.5 && h < 3) return "m";
  if (h >= 15 && h < 40) return "cmu";  // CMU's ASF length unit, 1 / 0.45 inch = 5.64 cm
  if (h >= 40 && h < 100) return "in";
  if (h >= 100 && h < 300) return "cm";
  if (h >= 500 && h < 3000) return "mm";
  return "unknown";
}

Motion Retarget(const Skeleton& source, const Motion& motion, const RetargetOptions& options,
                RetargetReport* report) {
  if (motion.num_frames <= 0) throw Error("retarget: the motion has no frames");
  if (motion.num_joints != source.num_joints())
    throw Error("retarget: motion and skeleton joint counts differ");
  const RetargetTarget target_kind = options.target;
  JointMap map = options.map;
  if (map.source.empty()) {
    map = DetectJointMap(source, target_kind);
  } else if (map.target != target_kind) {
    throw UsageError("retarget: the joint map is for " +
                     std::string(RetargetTargetName(map.target)) + ", the target is " +
                     std::string(RetargetTargetName(target_kind)));
  }
  CheckJointMap(map, source);
  const Skeleton tgt = TargetSkeleton(target_kind);
  const int nt = tgt.num_joints();
  const int ns = source.num_joints();
  const KeyJoints key = Keys(target_kind);
  std::vector<int> src(nt, -1);
  for (int t = 0; t < nt; ++t)
    if (!map.source[t].empty()) src[t] = source.Find(map.source[t]);

  // Unmapped joints in between: anchor above, anchor below, fraction of the target length.
  struct Between {
    int t, above, below;
    double frac;
  };
  std::vector<Between> between;
  for (int t = 0; t < nt; ++t) {
    if (src[t] >= 0) continue;
    int a = tgt.parents[t];
    while (src[a] < 0) a = tgt.parents[a];
    double to_t = 0;
    for (int k = t; k != a; k = tgt.parents[k]) to_t += tgt.offsets[k].norm();
    int d = t;
    double rest = 0;
    do {
      d = tgt.Children(d)[0];
      rest += tgt.offsets[d].norm();
    } while (src[d] < 0);
    between.push_back({t, a, d, to_t / std::max(1e-12, to_t + rest)});
  }

  // Source world pose of every frame.
  const WorldPose& sw = detail::ThreadWorldPose(detail::kRetargetSource, source, motion);
  auto sp = [&](int f, int t) -> const Eigen::Vector3d& { return sw.position(f, src[t]); };

  // Up axis: hips to head, averaged over the clip, snapped to the nearest axis.
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  for (int f = 0; f < motion.num_frames; ++f) {
    const Eigen::Vector3d d = sp(f, key.head) - sp(f, key.hips);
    if (d.norm() > 0) up += d.normalized();
  }
  {
    int k = 1;
    up.cwiseAbs().maxCoeff(&k);
    const double s = up[k] < 0 ? -1.0 : 1.0;
    up.setZero();
    up[k] = s;
  }
  const Eigen::Quaterniond to_y = Eigen::Quaterniond::FromTwoVectors(up, Eigen::Vector3d::UnitY());

  // Leg lengths (frame 0, source units) and the root scale.
  auto leg = [&](int f, int upper, int lower, int foot) {
    return (sp(f, lower) - sp(f, upper)).norm() + (sp(f, foot) - sp(f, lower)).norm();
  };
  const double src_leg = 0.5 * (leg(0, key.left_upper_leg, key.left_lower_leg, key.left_foot) +
                                leg(0, key.right_upper_leg, key.right_lower_leg, key.right_foot));
  const double tgt_leg = tgt.offsets[key.left_lower_leg].norm() + tgt.offsets[key.left_foot].norm();
  if (!(src_leg > 0)) throw Error("retarget: the source legs have zero length");
  const double scale = tgt_leg / src_leg;

  // Alignment pose: the rest pose (identity rotations, frame-0 translations) if it stands.
  Motion rest = Motion::Zero(1, ns, motion.frame_time);
  for (int j = 0; j < ns; ++j) rest.translation(0, j) = motion.translation(0, j);
  std::vector<Eigen::Vector3d> rest_pos(ns);
  std::vector<Eigen::Quaterniond> rest_rot(ns);
  ForwardKinematicsFrame(source, rest, 0, rest_pos.data(), rest_rot.data());
  auto stands = [&]() {
    auto dir = [&](int a, int b) {
      const Eigen::Vector3d d = to_y * (rest_pos[src[b]] - rest_pos[src[a]]);
      return d.norm() > 0 ? Eigen::Vector3d(d.normalized()) : Eigen::Vector3d::Zero();
    };
    return dir(key.hips, key.head).y() > 0.8 && dir(key.left_upper_leg, key.left_foot).y() < -0.8 &&
           dir(key.right_upper_leg, key.right_foot).y() < -0.8;
  };
  const bool use_rest = options.align == 1 || (options.align == 0 && stands());

  std::vector<Eigen::Vector3d> v(nt);
  std::vector<Eigen::Quaterniond> ref(nt), local(nt), world(nt), align(nt);
  auto place = [&](const Eigen::Vector3d* pos, const Eigen::Quaterniond* rot, bool with_ref) {
    for (int t = 0; t < nt; ++t)
      if (src[t] >= 0) {
        v[t] = to_y * pos[src[t]];
        if (with_ref) ref[t] = to_y * rot[src[t]] * align[t];
      }
    for (const auto& b : between) {
      v[b.t] = v[b.above] + b.frac * (v[b.below] - v[b.above]);
      if (with_ref) ref[b.t] = ref[b.above].slerp(b.frac, ref[b.below]);
    }
  };
  {
    const Eigen::Vector3d* apos = use_rest ? rest_pos.data() : &sw.positions[0];
    const Eigen::Quaterniond* arot = use_rest ? rest_rot.data() : &sw.rotations[0];
    place(apos, arot, false);
    FitPoseToPositions(tgt, v.data(), nullptr, local.data(), world.data());
    for (int t = 0; t < nt; ++t)
      align[t] = src[t] >= 0 ? ((to_y * arot[src[t]]).conjugate() * world[t]).normalized()
                             : Eigen::Quaterniond::Identity();
  }

  Motion out = Motion::Zero(motion.num_frames, nt, motion.frame_time);
  std::vector<double> sum(nt, 0.0), worst(nt, -1.0);
  std::vector<int> worst_frame(nt, 0);
  for (int f = 0; f < motion.num_frames; ++f) {
    place(&sw.positions[sw.num_joints * static_cast<std::size_t>(f)],
          &sw.rotations[sw.num_joints * static_cast<std::size_t>(f)], true);
    FitPoseToPositions(tgt, v.data(), ref.data(), &out.rotations[out.Index(f, 0)], world.data());
    for (int t = 0; t < nt; ++t)
      out.translation(f, t) = tgt.parents[t] < 0 ? Eigen::Vector3d(scale * v[t]) : tgt.offsets[t];
    for (int t = 1; t < nt; ++t) {
      const int p = tgt.parents[t];
      const Eigen::Vector3d a = world[p] * tgt.offsets[t];
      const Eigen::Vector3d b = v[t] - v[p];
      double angle = 0;
      if (a.norm() > 1e-12 && b.norm() > 1e-12)
        angle = RadToDeg(std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)));
      sum[t] += angle;
      if (angle > worst[t]) {
        worst[t] = angle;
        worst_frame[t] = f;
      }
    }
  }
  if (options.floor_to_zero) {
    double rest_low = std::numeric_limits<double>::infinity();
    for (const auto& p : RestPositions(tgt)) rest_low = std::min(rest_low, p.y());
    const double shift = FloorHeight(tgt, out) - rest_low;
    for (int f = 0; f < out.num_frames; ++f)
      for (int t = 0; t < nt; ++t)
        if (tgt.parents[t] < 0) out.translation(f, t).y() -= shift;
  }
  if (report) {
    *report = RetargetReport{};
    report->preset = map.preset;
    const double head = (sp(0, key.head) - sp(0, key.hips)).norm();
    const Skeleton& s = tgt;
    const double tgt_head = (RestPositions(s)[key.head] - RestPositions(s)[key.hips]).norm();
    report->source_height = (src_leg + head) * 1.75 / (tgt_leg + tgt_head);
    report->source_units = GuessUnits(report->source_height);
    report->root_scale = scale;
    report->source_up = AxisName(up);
    report->alignment = use_rest ? "rest" : "frame0";
    double total = 0;
    report->worst_deg = -1;
    for (int t = 1; t < nt; ++t) {
      RetargetJointError e;
      e.joint = tgt.names[t];
      e.mean_deg = sum[t] / motion.num_frames;
      e.worst_deg = worst[t];
      e.worst_frame = worst_frame[t];
      total += sum[t];
      if (e.worst_deg > report->worst_deg) {
        report->worst_deg = e.worst_deg;
        report->worst_joint = e.joint;
        report->worst_frame = e.worst_frame;
      }
      report->joints.push_back(e);
    }
    report->mean_deg = total / (static_cast<double>(motion.num_frames) * (nt - 1));
  }
  return out;
}

}  // namespace mocap
