#include "mocap/retarget.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstring>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "detail/angles.h"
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

// A toe joint of the target: a leaf named "...Toe" or "...Toes". When the source has none,
// it is synthesized from the foot (see Retarget).
bool IsToeLeaf(const Skeleton& target, int t) {
  const std::string& n = target.names[static_cast<std::size_t>(t)];
  const auto ends = [&](const char* suffix) {
    const std::size_t k = std::strlen(suffix);
    return n.size() >= k && n.compare(n.size() - k, k, suffix) == 0;
  };
  return (ends("Toe") || ends("Toes")) && target.Children(t).empty() && target.parents[t] >= 0;
}

// How an unmapped target joint is made.
enum class Fill { kMapped, kBetween, kToe, kMissing };

// Per target joint: mapped, "in between" (a mapped ancestor above, and a mapped joint below
// along the chain of first children: mvn23's Chest2 and Chest3 from a two-segment spine, a
// Spine or Chest the source lacks), a toe synthesized from its mapped foot, or missing.
std::vector<Fill> FillKinds(const JointMap& map, const Skeleton& source, const Skeleton& target) {
  const int n = target.num_joints();
  std::vector<Fill> out(static_cast<std::size_t>(n), Fill::kMissing);
  std::vector<bool> mapped(static_cast<std::size_t>(n));
  for (int t = 0; t < n; ++t)
    mapped[t] = static_cast<int>(map.source.size()) > t && !map.source[t].empty() &&
                source.Find(map.source[t]) >= 0;
  for (int t = 0; t < n; ++t) {
    if (mapped[t]) {
      out[t] = Fill::kMapped;
      continue;
    }
    int a = target.parents[t];
    while (a >= 0 && !mapped[a]) a = target.parents[a];
    if (a < 0) continue;
    if (IsToeLeaf(target, t) && mapped[target.parents[t]]) {
      out[t] = Fill::kToe;
      continue;
    }
    int d = t;
    while (true) {
      const auto ch = target.Children(d);
      if (ch.empty()) break;
      d = ch[0];
      if (mapped[d]) {
        out[t] = Fill::kBetween;
        break;
      }
    }
  }
  return out;
}

// Unmapped target joints that cannot be made from the mapped ones.
std::vector<std::string> MissingJoints(const JointMap& map, const Skeleton& source,
                                       const Skeleton& target) {
  std::vector<std::string> out;
  const auto fill = FillKinds(map, source, target);
  for (int t = 0; t < target.num_joints(); ++t)
    if (fill[t] == Fill::kMissing) out.push_back(target.names[t]);
  return out;
}

// --- Matching joints by meaning ---------------------------------------------------------------
//
// For skeletons no preset names completely. Each source joint's name (after any "ns:" prefix)
// is cut into words (at '_', '.', '-', ' ', and case changes: "lShldr" -> l shldr,
// "LeftUpLeg" -> left up leg, "UpperLeg_L" -> upper leg l) and read as a side (left / right /
// l / r) and a part (the other words joined, trailing digits dropped, a trailing "bend"
// dropped). Twist and roll bones, fingers and end markers are never matched. Then, per side:
//   Foot     the shallowest joint named foot / ankle
//   LowerLeg its nearest ancestor named leg / lowerleg / knee / shin / calf / tibia
//   UpperLeg that one's nearest ancestor named upleg / upperleg / thigh / hip / femur
//   Toes     the shallowest descendant of Foot named toe / toes / toebase / ball (or none)
//   Hand     the shallowest joint named hand / wrist
//   LowerArm its nearest ancestor named forearm / lowerarm / elbow
//   UpperArm that one's nearest ancestor named arm / upperarm / shldr / shoulder / humerus
//   Shoulder that one's nearest ancestor named shoulder / collar / clavicle (or none)
// and on the centre line: Chest = the nearest common ancestor of the two upper arms (where the
// arms branch off), Hips = that of the two upper legs and Chest, Head = the shallowest
// descendant of Chest named head, Neck = its shallowest ancestor below Chest named neck (or
// none), Spine = of the joints between Hips and Chest the one nearest 40% of the way up (where
// mocap21 has it), or none. Joints left out are made in between or synthesized (FillKinds).

struct NameParts {
  int side = 0;       // -1 left, +1 right, 0 none
  std::string part;   // the other words, lower case, joined
  bool skip = false;  // twist / roll bone, finger, end marker
};

NameParts ReadName(const std::string& full) {
  std::string name = full.substr(full.rfind(':') == std::string::npos ? 0 : full.rfind(':') + 1);
  std::vector<std::string> words;
  std::string cur;
  auto flush = [&]() {
    if (!cur.empty()) words.push_back(cur);
    cur.clear();
  };
  const auto up = [](char c) { return c >= 'A' && c <= 'Z'; };
  const auto low = [](char c) { return c >= 'a' && c <= 'z'; };
  for (std::size_t i = 0; i < name.size(); ++i) {
    const char c = name[i];
    if (c == '_' || c == '.' || c == '-' || c == ' ') {
      flush();
      continue;
    }
    // A new word at lower -> upper ("lShldr"), and before the last capital of a run that a
    // lower-case letter follows ("LHip" -> L Hip).
    if (up(c) && !cur.empty() &&
        (low(cur.back()) || (up(cur.back()) && i + 1 < name.size() && low(name[i + 1]))))
      flush();
    cur += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  flush();
  NameParts out;
  static const char* const kSkipWords[] = {
      "twist",  "roll",   "end",   "nub",    "tip",    "site",    "top",    "thumb",      "index",
      "middle", "ring",   "pinky", "little", "finger", "fingers", "carpal", "metacarpal", "eye",
      "jaw",    "toeend", "share", "adj",    "ik",     "pole",    "target", "prop",       "weapon"};
  // Words that only say which rig a joint belongs to ("Bip01 L Thigh", "CC_Base_L_Calf",
  // "DEF-thigh.L").
  const auto rig_word = [](const std::string& w) {
    if (w.rfind("bip", 0) == 0 && w.find_first_not_of("0123456789", 3) == std::string::npos)
      return true;
    return w == "cc" || w == "base" || w == "def" || w == "jnt" || w == "bn" || w == "mixamorig";
  };
  for (const auto& w : words) {
    if (rig_word(w)) continue;
    if (w == "left" || w == "l") {
      out.side = out.side == 0 ? -1 : out.side;
      continue;
    }
    if (w == "right" || w == "r") {
      out.side = out.side == 0 ? 1 : out.side;
      continue;
    }
    for (const char* k : kSkipWords)
      if (w == k) out.skip = true;
    out.part += w;
  }
  while (!out.part.empty() && out.part.back() >= '0' && out.part.back() <= '9') out.part.pop_back();
  if (out.part.size() > 4 && out.part.compare(out.part.size() - 4, 4, "bend") == 0)
    out.part.resize(out.part.size() - 4);
  return out;
}

bool OneOf(const std::string& s, std::initializer_list<const char*> set) {
  for (const char* x : set)
    if (s == x) return true;
  return false;
}

// The source names of the mocap21 joints found by meaning ("" = none found).
std::array<std::string, mocap21::kCount> MatchByMeaning(const Skeleton& src) {
  const int n = src.num_joints();
  std::vector<NameParts> parts(static_cast<std::size_t>(n));
  std::vector<int> depth(static_cast<std::size_t>(n), 0);
  for (int j = 0; j < n; ++j) {
    parts[j] = ReadName(src.names[j]);
    if (src.is_end_site.size() == static_cast<std::size_t>(n) && src.is_end_site[j])
      parts[j].skip = true;
    depth[j] = src.parents[j] < 0 ? 0 : depth[src.parents[j]] + 1;
  }
  auto is = [&](int j, int side, std::initializer_list<const char*> set) {
    return j >= 0 && !parts[j].skip && parts[j].side == side && OneOf(parts[j].part, set);
  };
  auto shallowest = [&](int side, std::initializer_list<const char*> set, int under) {
    int best = -1;
    for (int j = 0; j < n; ++j) {
      if (!is(j, side, set)) continue;
      if (under >= 0) {
        int a = src.parents[j];
        while (a >= 0 && a != under) a = src.parents[a];
        if (a != under) continue;
      }
      if (best < 0 || depth[j] < depth[best]) best = j;
    }
    return best;
  };
  auto ancestor = [&](int j, int side, std::initializer_list<const char*> set) {
    if (j < 0) return -1;
    for (int a = src.parents[j]; a >= 0; a = src.parents[a])
      if (is(a, side, set)) return a;
    return -1;
  };
  auto lca = [&](int a, int b) {
    if (a < 0 || b < 0) return -1;
    while (depth[a] > depth[b]) a = src.parents[a];
    while (depth[b] > depth[a]) b = src.parents[b];
    while (a != b) {
      a = src.parents[a];
      b = src.parents[b];
      if (a < 0 || b < 0) return -1;  // two roots
    }
    return a;
  };
  using namespace mocap21;
  std::array<int, kCount> j{};
  j.fill(-1);
  for (int side : {-1, 1}) {
    const bool left = side < 0;
    const int foot = shallowest(side, {"foot", "ankle"}, -1);
    const int lower_leg =
        ancestor(foot, side, {"leg", "lowerleg", "knee", "shin", "calf", "tibia", "leglower"});
    const int upper_leg =
        ancestor(lower_leg, side, {"upleg", "upperleg", "thigh", "hip", "femur", "legupper"});
    const int toes = foot < 0 ? -1 : shallowest(side, {"toe", "toes", "toebase", "ball"}, foot);
    const int hand = shallowest(side, {"hand", "wrist"}, -1);
    const int lower_arm = ancestor(hand, side, {"forearm", "lowerarm", "elbow", "armlower"});
    const int upper_arm =
        ancestor(lower_arm, side, {"arm", "upperarm", "shldr", "shoulder", "humerus", "armupper"});
    const int shoulder = ancestor(upper_arm, side, {"shoulder", "collar", "clavicle", "clav"});
    j[left ? LeftFoot : RightFoot] = foot;
    j[left ? LeftLowerLeg : RightLowerLeg] = lower_leg;
    j[left ? LeftUpperLeg : RightUpperLeg] = upper_leg;
    j[left ? LeftToes : RightToes] = toes;
    j[left ? LeftHand : RightHand] = hand;
    j[left ? LeftLowerArm : RightLowerArm] = lower_arm;
    j[left ? LeftUpperArm : RightUpperArm] = upper_arm;
    j[left ? LeftShoulder : RightShoulder] = shoulder;
  }
  j[Chest] = lca(j[LeftUpperArm], j[RightUpperArm]);
  j[Hips] = lca(lca(j[LeftUpperLeg], j[RightUpperLeg]), j[Chest]);
  if (j[Chest] >= 0 && j[Hips] >= 0) {
    // The arms' branch point must lie above the legs' (a chest, not the hips themselves).
    if (j[Chest] == j[Hips]) j[Chest] = -1;
    j[Head] = j[Chest] < 0 ? -1 : shallowest(0, {"head"}, j[Chest]);
    if (j[Head] >= 0) {
      for (int a = src.parents[j[Head]]; a >= 0 && a != j[Chest]; a = src.parents[a])
        if (is(a, 0, {"neck", "necklower"})) j[Neck] = a;  // ends at the shallowest
    }
    if (j[Chest] >= 0) {
      // Joints between Hips and Chest, with their height up the chain.
      const auto rest = RestPositions(src);
      std::vector<int> chain;
      for (int a = src.parents[j[Chest]]; a >= 0 && a != j[Hips]; a = src.parents[a])
        chain.push_back(a);
      double total = 0;
      std::vector<double> at(chain.size());
      {
        int prev = j[Hips];
        for (std::size_t k = chain.size(); k-- > 0;) {
          total += (rest[chain[k]] - rest[prev]).norm();
          at[k] = total;
          prev = chain[k];
        }
        total += (rest[j[Chest]] - rest[prev]).norm();
      }
      double best = 1e300;
      for (std::size_t k = 0; k < chain.size() && total > 0; ++k) {
        const double d = std::fabs(at[k] / total - 0.4);
        if (at[k] > 1e-9 * total && d < best) best = d, j[Spine] = chain[k];
      }
    }
  }
  // A limb must hang below the Hips found (else it is not this body's).
  auto below = [&](int joint, int root) {
    for (int a = joint; a >= 0; a = src.parents[a])
      if (a == root) return true;
    return false;
  };
  if (j[Hips] >= 0)
    for (int t = 1; t < kCount; ++t)
      if (j[t] >= 0 && !below(j[t], j[Hips])) j[t] = -1;
  std::array<std::string, kCount> out;
  for (int t = 0; t < kCount; ++t)
    if (j[t] >= 0) out[t] = src.names[j[t]];
  return out;
}

JointMap FromMeaning(const Skeleton& source, RetargetTarget target) {
  const auto names = MatchByMeaning(source);
  JointMap m;
  m.target = target;
  m.preset = "by-meaning";
  if (target == RetargetTarget::Mocap21) {
    for (const auto& j : names) m.source.push_back(j);
  } else {
    for (int k : kMvnFromMocap21) m.source.push_back(k < 0 ? "" : names[k]);
  }
  return m;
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
  out.emplace_back("by-meaning");
  return out;
}

JointMap PresetJointMap(std::string_view preset, const Skeleton& source, RetargetTarget target) {
  if (preset == "by-meaning") {
    JointMap m = FromMeaning(source, target);
    CheckJointMap(m, source);
    return m;
  }
  for (const auto& p : kPresets)
    if (preset == p.name) {
      JointMap m = FromPreset(p, DetectPrefix(source), target);
      const Skeleton tgt = TargetSkeleton(target);
      for (int t = 0; t < tgt.num_joints(); ++t)  // toes the source lacks are synthesized
        if (IsToeLeaf(tgt, t) && source.Find(m.source[t]) < 0) m.source[t].clear();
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
  JointMap best_map;
  for (int i = 0; i < static_cast<int>(std::size(kPresets)); ++i) {
    JointMap m = FromPreset(kPresets[i], prefix, target);
    // A preset fits when every joint it names exists, except toes the source may lack (they
    // are synthesized).
    bool absent = false;
    for (int t = 0; t < tgt.num_joints(); ++t) {
      if (m.source[t].empty() || source.Find(m.source[t]) >= 0) continue;
      if (IsToeLeaf(tgt, t))
        m.source[t].clear();
      else
        absent = true;
    }
    auto missing = MissingJoints(m, source, tgt);
    if (absent && missing.empty()) {
      for (int t = 0; t < tgt.num_joints(); ++t)
        if (!m.source[t].empty() && source.Find(m.source[t]) < 0) missing.push_back(tgt.names[t]);
    }
    int found = 0;
    for (const auto& s : m.source) found += !s.empty() && source.Find(s) >= 0;
    const int score = (missing.empty() ? 1000 : 0) + 2 * found +
                      (source.Find(prefix + kPresets[i].signature) >= 0 ? 1 : 0);
    if (score > best_score) {
      best_score = score;
      best = i;
      best_missing = missing;
      best_map = m;
    }
  }
  if (best_missing.empty()) return best_map;
  // No preset names every joint: match the joints by meaning.
  const JointMap meaning = FromMeaning(source, target);
  std::vector<std::string> unknown;
  for (const auto& s : meaning.source)
    if (!s.empty() && source.Find(s) < 0) unknown.push_back(s);
  const auto missing = MissingJoints(meaning, source, tgt);
  if (missing.empty() && unknown.empty()) return meaning;
  throw SkeletonError(-1, "no joint map fits this skeleton: the closest preset (" +
                              std::string(kPresets[best].name) + ") leaves " +
                              std::string(RetargetTargetName(target)) + " joints unmapped: " +
                              Join(best_missing) + "; matching joint names by meaning finds no " +
                              Join(missing) + "; give a map file (--map)");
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
  const std::vector<Fill> fill = FillKinds(map, source, tgt);

  // Unmapped joints in between: anchor above, anchor below, fraction of the target length.
  struct Between {
    int t, above, below;
    double frac;
  };
  std::vector<Between> between;
  std::vector<int> toes;  // synthesized toe joints (their parent, the foot, is mapped)
  for (int t = 0; t < nt; ++t) {
    if (src[t] >= 0) continue;
    if (fill[t] == Fill::kToe) {
      toes.push_back(t);
      continue;
    }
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

  // Up axis: feet to hips and hips to head, averaged over the clip, snapped to the nearest
  // axis. The legs keep it when the trunk leans far forward (a stooped elderly walk's head is
  // further ahead of the hips than above them).
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  for (int f = 0; f < motion.num_frames; ++f) {
    const Eigen::Vector3d trunk = sp(f, key.head) - sp(f, key.hips);
    const Eigen::Vector3d legs =
        sp(f, key.hips) - 0.5 * (sp(f, key.left_foot) + sp(f, key.right_foot));
    if (trunk.norm() > 0) up += trunk.normalized();
    if (legs.norm() > 0) up += legs.normalized();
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
  if (!(src_leg > 0))
    throw SkeletonError(key.left_upper_leg, "retarget: the source legs have zero length");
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
    // A synthesized toe sits on its foot, so the fit leaves the foot at its twist reference:
    // the source foot's own rotation (aligned), with the toe at the canonical rest offset.
    for (int t : toes) {
      const int foot = tgt.parents[t];
      v[t] = v[foot];
      if (with_ref) ref[t] = ref[foot];
    }
  };
  const Eigen::Vector3d* apos = use_rest ? rest_pos.data() : &sw.positions[0];
  const Eigen::Quaterniond* arot = use_rest ? rest_rot.data() : &sw.rotations[0];
  std::vector<Eigen::Vector3d> v_align;
  std::vector<Eigen::Quaterniond> world_align, ref_align;
  {
    place(apos, arot, false);
    FitPoseToPositions(tgt, v.data(), nullptr, local.data(), world.data());
    for (int t = 0; t < nt; ++t)
      align[t] = src[t] >= 0 ? ((to_y * arot[src[t]]).conjugate() * world[t]).normalized()
                             : Eigen::Quaterniond::Identity();
    world_align = world;
    place(apos, arot, true);
    v_align = v;
    ref_align = ref;
  }

  // A mapped joint with several children gets the rotation that best points the canonical
  // bones at the source's (least squares). That is right while the source bones are rigid with
  // the source joint. Where one of them moves against it (CMU's and Xia's Hips -> Spine goes
  // through LowerBack and their legs through LHipJoint / RHipJoint, MVN's spine through Chest),
  // that fit would tilt the joint with every move of that bone, and a bone held away from its
  // rest direction all clip long (Xia's hip joints) would be misread as a tilt of the whole
  // pelvis. Such a joint is fitted to the source's own shape instead: the source bones' mean
  // directions over the clip (in the source joint's frame) are posed rigidly to best match
  // their directions in each frame (least squares, centre-line bones at kCentreWeight so that
  // the hips follow the legs more than a bending lower back), and the canonical bones take the
  // pose that best fits that mean shape. For rigid bones this is the plain fit, so sources
  // whose bones are all rigid (Bandai-Namco) are fitted exactly as before.
  constexpr double kRigidDeg = 0.05;
  constexpr double kCentreWeight = 0.25;
  std::vector<bool> shape_fit(nt, false);
  std::vector<std::vector<int>> shape_children(nt);
  std::vector<std::vector<Eigen::Vector3d>> shape_mean(nt);  // mean directions, source frame
  std::vector<std::vector<double>> shape_weight(nt);
  std::vector<Eigen::Quaterniond> shape_offset(nt, Eigen::Quaterniond::Identity());
  const auto kabsch = [](const std::vector<Eigen::Vector3d>& from,
                         const std::vector<Eigen::Vector3d>& to, const std::vector<double>& w) {
    Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
    for (std::size_t i = 0; i < from.size(); ++i)
      if (from[i].norm() > 1e-12 && to[i].norm() > 1e-12)
        h += w[i] * to[i].normalized() * from[i].normalized().transpose();
    return NearestRotation(h);
  };
  {
    struct Probe {
      int t, c;
      Eigen::Vector3d rest;  // the child's direction in the source joint's frame, aligned
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      double worst = 0;
    };
    std::vector<Probe> probes;
    for (int t = 0; t < nt; ++t) {
      if (src[t] < 0) continue;
      const auto ch = tgt.Children(t);
      if (ch.size() < 2) continue;
      for (int c : ch) {
        if (fill[c] == Fill::kToe) continue;
        const Eigen::Vector3d d = (to_y * arot[src[t]]).conjugate() * (v_align[c] - v_align[t]);
        if (d.norm() > 1e-12) probes.push_back({t, c, d.normalized()});
      }
    }
    if (!probes.empty()) {
      for (int f = 0; f < motion.num_frames; ++f) {
        const std::size_t row = sw.num_joints * static_cast<std::size_t>(f);
        place(&sw.positions[row], &sw.rotations[row], false);
        for (auto& p : probes) {
          const Eigen::Vector3d d =
              (to_y * sw.rotations[row + src[p.t]]).conjugate() * (v[p.c] - v[p.t]);
          if (d.norm() <= 1e-12) {
            p.worst = 180.0;
            continue;
          }
          p.sum += d.normalized();
          p.worst = std::max(
              p.worst, RadToDeg(std::acos(std::clamp(d.normalized().dot(p.rest), -1.0, 1.0))));
        }
      }
      for (const auto& p : probes)
        if (p.worst > kRigidDeg) shape_fit[p.t] = true;
      for (const auto& p : probes) {
        if (!shape_fit[p.t] || p.sum.norm() <= 1e-12) continue;
        const bool centre = tgt.names[p.c].find("Left") == std::string::npos &&
                            tgt.names[p.c].find("Right") == std::string::npos;
        shape_children[p.t].push_back(p.c);
        shape_mean[p.t].push_back(p.sum.normalized());
        shape_weight[p.t].push_back(centre ? kCentreWeight : 1.0);
      }
      for (int t = 0; t < nt; ++t) {
        if (shape_children[t].size() < 2) {
          shape_fit[t] = false;
          continue;
        }
        std::vector<Eigen::Vector3d> offs;
        for (int c : shape_children[t]) offs.push_back(tgt.offsets[c]);
        shape_offset[t] = kabsch(offs, shape_mean[t], shape_weight[t]);
      }
    }
  }
  const bool any_shape_fit = std::find(shape_fit.begin(), shape_fit.end(), true) != shape_fit.end();

  Motion out = Motion::Zero(motion.num_frames, nt, motion.frame_time);
  // Each source bone's direction in its target parent's frame, every frame (for the report).
  std::vector<Eigen::Vector3d> seen;
  if (report) seen.resize(static_cast<std::size_t>(motion.num_frames) * nt);
  std::vector<double> raw_sum(nt, 0.0), raw_worst(nt, 0.0);
  std::vector<Eigen::Vector3d> now;
  for (int f = 0; f < motion.num_frames; ++f) {
    const std::size_t row = sw.num_joints * static_cast<std::size_t>(f);
    place(&sw.positions[row], &sw.rotations[row], true);
    FitPoseToPositions(tgt, v.data(), ref.data(), &out.rotations[out.Index(f, 0)], world.data());
    if (any_shape_fit) {
      for (int t = 0; t < nt; ++t) {
        if (!shape_fit[t]) continue;
        // The mean shape, carried by the source joint, posed onto this frame's bones.
        const Eigen::Quaterniond frame = to_y * sw.rotations[row + src[t]];
        std::vector<Eigen::Vector3d> from;
        now.clear();
        for (std::size_t i = 0; i < shape_children[t].size(); ++i) {
          from.push_back(frame * shape_mean[t][i]);
          now.push_back(v[shape_children[t][i]] - v[t]);
        }
        world[t] = (kabsch(from, now, shape_weight[t]) * frame * shape_offset[t]).normalized();
      }
      for (int t = 0; t < nt; ++t) {
        const int p = tgt.parents[t];
        if (shape_fit[t] || (p >= 0 && shape_fit[p]))
          out.rotation(f, t) = p < 0 ? world[t] : (world[p].conjugate() * world[t]).normalized();
      }
    }
    for (int t = 0; t < nt; ++t)
      out.translation(f, t) = tgt.parents[t] < 0 ? Eigen::Vector3d(scale * v[t]) : tgt.offsets[t];
    if (!report) continue;
    for (int t = 1; t < nt; ++t) {
      const int p = tgt.parents[t];
      const Eigen::Vector3d b = v[t] - v[p];
      const double raw = detail::AngleDegrees(world[p] * tgt.offsets[t], b);
      raw_sum[t] += raw;
      raw_worst[t] = std::max(raw_worst[t], raw);
      seen[static_cast<std::size_t>(f) * nt + t] = world[p].conjugate() * b;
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
    // The figure's height as `mocap info` gives it (ops.h), along the source's up axis.
    report->source_height = FigureHeight(source, motion, up);
    // Only reported: the root scale comes from the leg lengths whatever the units.
    report->source_units = GuessLengthUnit(report->source_height).name;
    report->root_scale = scale;
    report->source_up = AxisName(up);
    report->alignment = use_rest ? "rest" : "frame0";
    for (int t = 0; t < nt; ++t) {
      report->sources.push_back(src[t] >= 0 ? source.names[src[t]] : "");
      if (fill[t] == Fill::kToe) {
        report->synthesized.push_back(
            tgt.names[t] + ": no source joint; placed at the canonical rest offset from " +
            tgt.names[tgt.parents[t]] + ", turning with the source " +
            source.names[src[tgt.parents[t]]] +
            " (its rotation, aligned so that the ankle is at rest in the alignment pose)");
      } else if (fill[t] == Fill::kBetween) {
        for (const auto& b : between)
          if (b.t == t)
            report->synthesized.push_back(
                tgt.names[t] + ": no source joint; on the line from " + tgt.names[b.above] + " (" +
                source.names[src[b.above]] + ") to " + tgt.names[b.below] + " (" +
                source.names[src[b.below]] + ") at " +
                std::to_string(static_cast<int>(std::lround(100 * b.frac))) +
                "% of the canonical length, with that share of the twist");
      }
      if (shape_fit[t])
        report->shape_fitted.push_back(
            tgt.names[t] + ": fitted to the source's own shape (bones leaving the source " +
            source.names[src[t]] + " move against it)");
    }
    // Per bone: the constant part of the difference (the source bone's mean direction in its
    // target parent's frame against the canonical bone), and each frame's departure from it.
    double total = 0, raw_total = 0;
    int bones = 0;
    report->worst_deg = -1;
    report->raw_worst_deg = 0;
    const auto nf = static_cast<std::size_t>(motion.num_frames);
    for (int t = 1; t < nt; ++t) {
      RetargetJointError e;
      e.joint = tgt.names[t];
      e.synthesized = fill[t] == Fill::kToe;
      Eigen::Vector3d mean_dir = Eigen::Vector3d::Zero();
      for (std::size_t f = 0; f < nf; ++f) {
        const Eigen::Vector3d& d = seen[f * nt + t];
        if (d.norm() > 1e-12) mean_dir += d.normalized();
      }
      double sum = 0;
      e.worst_deg = 0;
      if (mean_dir.norm() > 1e-12) {
        e.rest_deg = detail::AngleDegrees(mean_dir, tgt.offsets[t]);
        for (std::size_t f = 0; f < nf; ++f) {
          const double a = detail::AngleDegrees(mean_dir, seen[f * nt + t]);
          sum += a;
          if (a > e.worst_deg) {
            e.worst_deg = a;
            e.worst_frame = static_cast<int>(f);
          }
        }
      }
      e.mean_deg = sum / motion.num_frames;
      e.raw_mean_deg = raw_sum[t] / motion.num_frames;
      e.raw_worst_deg = raw_worst[t];
      report->joints.push_back(e);
      if (e.synthesized) continue;  // no source bone to compare with
      ++bones;
      total += sum;
      raw_total += raw_sum[t];
      report->raw_worst_deg = std::max(report->raw_worst_deg, e.raw_worst_deg);
      if (e.worst_deg > report->worst_deg) {
        report->worst_deg = e.worst_deg;
        report->worst_joint = e.joint;
        report->worst_frame = e.worst_frame;
      }
    }
    report->mean_deg = total / (static_cast<double>(motion.num_frames) * std::max(1, bones));
    report->raw_mean_deg =
        raw_total / (static_cast<double>(motion.num_frames) * std::max(1, bones));
  }
  return out;
}

}  // namespace mocap
