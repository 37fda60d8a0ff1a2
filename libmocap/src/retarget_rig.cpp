// CanonicalToRig: a mocap21 motion onto any BVH skeleton (retarget.h gives the method).
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "detail/angles.h"
#include "detail/feet_level.h"
#include "detail/order_stats.h"
#include "mocap/bvh.h"
#include "mocap/canonical.h"
#include "mocap/error.h"
#include "mocap/fk.h"
#include "mocap/ik.h"
#include "mocap/ops.h"
#include "mocap/retarget.h"

namespace mocap {

namespace {

// "+Y", "-Z", ... (RetargetReport::source_up) as a unit vector.
Eigen::Vector3d AxisVector(const std::string& name) {
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  if (name.size() != 2 || (name[0] != '+' && name[0] != '-') || name[1] < 'X' || name[1] > 'Z')
    throw Error("retarget: unexpected up axis '" + name + "'");
  v[name[1] - 'X'] = name[0] == '-' ? -1.0 : 1.0;
  return v;
}

bool HasTranslation(const BvhJoint& j) {
  for (Channel c : j.channels)
    if (!IsRotation(c)) return true;
  return false;
}

// A figure's floor along `up`: the 5th percentile over its frames of its lowest foot joint.
double FeetFloor(const WorldPose& p, const std::vector<int>& joints, const Eigen::Vector3d& up) {
  std::vector<double> lowest;
  for (int f = 0; f < p.num_frames; ++f) {
    double y = up.dot(p.position(f, joints[0]));
    for (int j : joints) y = std::min(y, up.dot(p.position(f, j)));
    lowest.push_back(y);
  }
  return lowest.empty() ? 0.0 : detail::LowerQuantile(&lowest, 0.05);
}

// The largest turn of a planted leg's thigh or shin that BendLegs makes, degrees: the issue's
// bar for a mapped bone is 5 degrees off the source's at worst.
constexpr double kLegTurnCapDegrees = 4.0;
// Frames over which a leg's correction blends in before a planted run and out after it.
constexpr int kLegBlendFrames = 4;
// A foot less than this off (metres, by leg length) is left as it is: IK on a straight leg bends
// its knee a little whatever the goal (SolveTwoBone never reaches the chain's full length).
constexpr double kLegLeaveMetres = 1e-4;

bool Above(const Skeleton& sk, int ancestor, int j) {
  for (j = sk.parents[j]; j >= 0; j = sk.parents[j])
    if (j == ancestor) return true;
  return false;
}

// One leg of frame f moved so that its ankle goes `drop` rig units down along `up` (up when
// negative) by two-bone IK on thigh, knee and ankle, the ankle's world rotation kept; if the
// thigh or the shin would turn by more than kLegTurnCapDegrees, the largest part of the move
// that turns neither by more. pos and rot: frame f's world pose before, updated by the caller.
void BendLeg(const Skeleton& sk, int thigh, int knee, int ankle, const Eigen::Vector3d& up,
             double drop, const std::vector<Eigen::Vector3d>& pos,
             const std::vector<Eigen::Quaterniond>& rot, Motion* out, int f) {
  Eigen::Quaterniond da, db;
  const auto solve = [&](double part) {
    SolveTwoBone(pos[thigh], pos[knee], pos[ankle], pos[ankle] - up * (drop * part), &da, &db,
                 true);
    return std::max(detail::AngleDegrees(pos[knee] - pos[thigh], da * (pos[knee] - pos[thigh])),
                    detail::AngleDegrees(pos[ankle] - pos[knee], db * (pos[ankle] - pos[knee])));
  };
  if (solve(1.0) > kLegTurnCapDegrees) {
    double lo = 0.0, hi = 1.0;
    for (int i = 0; i < 20; ++i) {
      const double mid = 0.5 * (lo + hi);
      (solve(mid) > kLegTurnCapDegrees ? hi : lo) = mid;
    }
    solve(lo);
  }
  // The thigh and what hangs from it above the knee turn by da, the knee and below by db.
  const int pt = sk.parents[thigh], pk = sk.parents[knee], pa = sk.parents[ankle];
  const Eigen::Quaterniond thigh_parent = pt < 0 ? Eigen::Quaterniond::Identity() : rot[pt];
  out->rotation(f, thigh) = (thigh_parent.conjugate() * da * rot[thigh]).normalized();
  out->rotation(f, knee) = ((da * rot[pk]).conjugate() * db * rot[knee]).normalized();
  out->rotation(f, ankle) = ((db * rot[pa]).conjugate() * rot[ankle]).normalized();
}

// The rig's planted feet as high above the rig's own floor as the canonical feet above theirs,
// by leg length (RigOptions::level_feet). The rig's bones follow the canonical directions with
// the rig's own lengths and foot shape, so a planted foot can float or sink (CMU's toes by up to
// 1.7 cm on a Bandai walk). On each frame where a canonical foot is planted (PlantedFrames), the
// lower of the rig's ankle and toe is compared with the canonical's lower one, each above its
// figure's floor (the 5th percentile of its lowest foot joint: the rig's own clip's, or its rest
// pose), and the body moves along up by the mean of what the planted feet are off, carried
// across the frames between contacts and smoothed over 5 frames. A rig whose two legs differ in
// length needs another shift on each leg's stance (CMU 01_01's by about 3 cm on a Bandai walk),
// and the smoothing leaves the feet either side of each change of stance off by up to 1.9 cm:
// there the leg itself finishes the job (BendLeg).
void LevelFeet(const Motion& canonical, const Skeleton& sk, const Motion& own, const JointMap& map,
               int carrier, const Eigen::Vector3d& up, double scale, Motion* out,
               RigReport* report) {
  const auto rig = [&](int c) { return map.source[c].empty() ? -1 : sk.Find(map.source[c]); };
  struct Foot {
    int ankle, toe, c_ankle, c_toe, thigh, knee;
  };
  std::vector<Foot> feet;
  std::vector<int> rig_joints, can_joints;
  for (const auto& [a, t] : {std::pair{mocap21::LeftFoot, mocap21::LeftToes},
                             std::pair{mocap21::RightFoot, mocap21::RightToes}}) {
    if (rig(a) < 0) continue;
    // mocap21's legs: upper leg, lower leg, foot, toes in a row.
    feet.push_back({rig(a), rig(t), a, t, rig(a - 2), rig(a - 1)});
    rig_joints.push_back(rig(a));
    if (rig(t) >= 0) rig_joints.push_back(rig(t));
    can_joints.push_back(a);
    can_joints.push_back(t);
  }
  const int nf = out->num_frames, nr = sk.num_joints();
  if (feet.empty() || nf < 2) return;
  const WorldPose cw = ForwardKinematics(Mocap21Skeleton(), canonical);
  const Eigen::Vector3d y = Eigen::Vector3d::UnitY();
  const double can_floor = FeetFloor(cw, can_joints, y);
  const double rig_floor = FeetFloor(ForwardKinematics(sk, own), rig_joints, up);
  std::vector<std::vector<char>> planted;
  for (const auto& foot : feet)
    planted.push_back(detail::PlantedFrames(cw, canonical.frame_time, foot.c_ankle, foot.c_toe));

  std::vector<Eigen::Vector3d> pos(nr);
  std::vector<Eigen::Quaterniond> rot(nr);
  // How far foot `ft` of frame f (its world pose in pos) is off the canonical's clearance, in rig
  // units along up: the lower of its ankle and toe above the rig's floor, less the canonical's
  // above its floor.
  const auto offset = [&](const Foot& ft, int f) {
    double r = up.dot(pos[ft.ankle]);
    if (ft.toe >= 0) r = std::min(r, up.dot(pos[ft.toe]));
    const double c = std::min(cw.position(f, ft.c_ankle).y(), cw.position(f, ft.c_toe).y());
    return (r - rig_floor) - (c - can_floor) / scale;
  };
  std::vector<double> shift(nf, 0.0);
  std::vector<char> known(nf, 0);
  std::vector<std::vector<double>> off(feet.size(), std::vector<double>(nf, 0.0));
  // The carrier's parent's world rotation each frame: moving the carrier does not turn it.
  const int cp = sk.parents[carrier];
  std::vector<Eigen::Quaterniond> parent(nf, Eigen::Quaterniond::Identity());
  for (int f = 0; f < nf; ++f) {
    ForwardKinematicsFrame(sk, *out, f, pos.data(), rot.data());
    if (cp >= 0) parent[f] = rot[cp];
    int n = 0;
    for (std::size_t k = 0; k < feet.size(); ++k) {
      off[k][f] = offset(feet[k], f);
      if (!planted[k][f]) continue;
      shift[f] += off[k][f];
      ++n;
    }
    if (n) {
      shift[f] /= n;
      known[f] = 1;
    }
  }
  const std::vector<double> smooth = detail::CarryAndSmooth(shift, known);
  for (int f = 0; f < nf; ++f)
    out->translation(f, carrier) -= parent[f].conjugate() * (up * smooth[f]);

  // Then each leg: what the shift leaves of each planted foot's offset, taken out by that leg's own
  // two-bone IK (thigh, knee, ankle), blended in and out over kLegBlendFrames around each
  // planted run and capped at kLegTurnCapDegrees of turn, so that the mapped bones stay within
  // the 5 degrees of the source's. A leg whose thigh, knee and ankle do not hang one
  // below the other is left as it is.
  std::vector<std::vector<double>> drop(feet.size(), std::vector<double>(nf, 0.0));
  std::vector<char> bend(feet.size(), 0);
  for (std::size_t k = 0; k < feet.size(); ++k) {
    const Foot& ft = feet[k];
    if (ft.thigh < 0 || ft.knee < 0 || !Above(sk, ft.thigh, ft.knee) ||
        !Above(sk, ft.knee, ft.ankle))
      continue;
    bend[k] = 1;
    std::vector<double> weight(nf, 0.0);
    for (int f = 0; f < nf;) {
      if (!planted[k][f]) {
        ++f;
        continue;
      }
      int e = f;
      while (e < nf && planted[k][e]) {
        drop[k][e] = off[k][e] - smooth[e];
        weight[e] = 1.0;
        ++e;
      }
      for (int d = 1; d <= kLegBlendFrames; ++d) {
        const double w = 1.0 - static_cast<double>(d) / (kLegBlendFrames + 1);
        for (const auto& [g, from] : {std::pair{f - d, f}, std::pair{e - 1 + d, e - 1}})
          if (g >= 0 && g < nf && !planted[k][g] && w > weight[g]) {
            weight[g] = w;
            drop[k][g] = w * drop[k][from];
          }
      }
      f = e;
    }
  }
  int contacts = 0;
  double before = 0, after = 0, sum_before = 0, sum_after = 0;
  for (int f = 0; f < nf; ++f) {
    ForwardKinematicsFrame(sk, *out, f, pos.data(), rot.data());
    for (std::size_t k = 0; k < feet.size(); ++k)
      if (bend[k] && std::abs(drop[k][f]) * scale > kLegLeaveMetres) {
        BendLeg(sk, feet[k].thigh, feet[k].knee, feet[k].ankle, up, drop[k][f], pos, rot, out, f);
        ForwardKinematicsFrame(sk, *out, f, pos.data(), rot.data());
      }
    for (std::size_t k = 0; k < feet.size(); ++k) {
      if (!planted[k][f]) continue;
      const double now = std::abs(offset(feet[k], f));
      ++contacts;
      sum_before += std::abs(off[k][f]);
      sum_after += now;
      before = std::max(before, std::abs(off[k][f]));
      after = std::max(after, now);
    }
  }
  if (report) {
    report->contact_frames = contacts;
    report->feet_off_before = before * scale;
    report->feet_off_after = after * scale;
    report->feet_mean_before = contacts ? sum_before * scale / contacts : 0.0;
    report->feet_mean_after = contacts ? sum_after * scale / contacts : 0.0;
  }
}
}  // namespace

BvhDocument CanonicalToRig(const Motion& canonical, const BvhDocument& rig,
                           const RigOptions& options, RigReport* report) {
  const Skeleton can = Mocap21Skeleton();
  if (canonical.num_joints != can.num_joints())
    throw UsageError("retarget: the canonical motion has " + std::to_string(canonical.num_joints) +
                     " joints, mocap21 " + std::to_string(can.num_joints()));
  if (canonical.num_frames <= 0) throw Error("retarget: the motion has no frames");
  Skeleton sk;
  Motion own;
  ToSkeletonMotion(rig, &sk, &own);
  const int nr = sk.num_joints();
  if (own.num_frames == 0) {  // a hierarchy without motion: its rest pose
    own = Motion::Zero(1, nr, canonical.frame_time);
    for (int j = 0; j < nr; ++j) own.translation(0, j) = sk.offsets[j];
  }
  if (options.keep &&
      (options.keep->num_joints != nr || options.keep->num_frames != canonical.num_frames))
    throw UsageError("retarget: the motion kept for the rig's own joints has " +
                     std::to_string(options.keep->num_frames) + " frames of " +
                     std::to_string(options.keep->num_joints) + " joints, expected " +
                     std::to_string(canonical.num_frames) + " of " + std::to_string(nr));

  // The rig's own clip onto the canonical skeleton: its up axis, leg scale, floor and alignment.
  // With keep, the kept motion is the rig's clip at these frames, and its retarget serves both.
  RetargetOptions ro;
  ro.map = options.map;
  RetargetReport rr;
  const Motion own_can = Retarget(sk, options.keep ? *options.keep : own, ro, &rr);
  JointMap map = ro.map.source.empty() ? DetectJointMap(sk) : ro.map;
  std::vector<int> driver(nr, -1);  // canonical joint driving each rig joint
  for (int c = 0; c < can.num_joints(); ++c)
    if (!map.source[c].empty()) driver[sk.Find(map.source[c])] = c;
  const int hips = sk.Find(map.source[mocap21::Hips]);
  const Eigen::Vector3d up = AxisVector(rr.source_up);
  const Eigen::Quaterniond w =
      Eigen::Quaterniond::FromTwoVectors(up, Eigen::Vector3d::UnitY()).conjugate();
  const double scale = rr.root_scale;  // canonical leg / rig leg

  std::vector<Eigen::Vector3d> rig_pos(nr), can_pos(can.num_joints());
  std::vector<Eigen::Quaterniond> rig_rot(nr), can_rot(can.num_joints());
  // Without keep: the constant alignment and the floor offset.
  std::vector<Eigen::Quaterniond> align(nr, Eigen::Quaterniond::Identity());
  Eigen::Vector3d lift = Eigen::Vector3d::Zero();
  if (!options.keep) {
    // The alignment pose: the rig's rest pose (frame-0 translations) or its first frame, and that
    // pose on the canonical skeleton.
    const bool rest = rr.alignment == "rest";
    Motion ref_rig = Motion::Zero(1, nr, own.frame_time);
    for (int j = 0; j < nr; ++j) {
      ref_rig.translation(0, j) = own.translation(0, j);
      if (!rest) ref_rig.rotation(0, j) = own.rotation(0, j);
    }
    Motion ref_can = Motion::Zero(1, can.num_joints(), own.frame_time);
    if (rest) {
      RetargetOptions one = ro;
      one.map = map;
      one.align = 1;
      ref_can = Retarget(sk, ref_rig, one);
    } else {
      for (int c = 0; c < can.num_joints(); ++c) {
        ref_can.rotation(0, c) = own_can.rotation(0, c);
        ref_can.translation(0, c) = own_can.translation(0, c);
      }
    }
    ForwardKinematicsFrame(sk, ref_rig, 0, rig_pos.data(), rig_rot.data());
    ForwardKinematicsFrame(can, ref_can, 0, can_pos.data(), can_rot.data());
    for (int j = 0; j < nr; ++j)
      if (driver[j] >= 0)
        align[j] = ((w * can_rot[driver[j]]).conjugate() * rig_rot[j]).normalized();

    // The floor offset: where the rig's own hips stand above W p / s in its first frame (along up).
    ForwardKinematicsFrame(sk, own, 0, rig_pos.data(), rig_rot.data());
    ForwardKinematicsFrame(can, own_can, 0, can_pos.data(), can_rot.data());
    lift = up * up.dot(rig_pos[hips] - w * can_pos[mocap21::Hips] / scale);
  }

  // The joint whose translation channels carry the root: the hips or the nearest above.
  int carrier = hips;
  while (carrier >= 0 && !HasTranslation(rig.joints[carrier])) carrier = sk.parents[carrier];
  if (carrier < 0)
    throw SkeletonError(hips,
                        "retarget: the rig has no translation channels at or above its hips '" +
                            sk.names[hips] + "', so the root cannot travel");

  // With the rig's own motion at these frames (keep), each mapped joint takes the change the
  // canonical motion makes to that motion's own canonical retarget, in the world: its rotation
  // W C(t) C_keep(t)^-1 W^-1 Q_keep(t), i.e. the alignment of every frame rather than of one pose.
  // Where the rig's bones are rigid this is the constant alignment above; where they are not
  // (CMU's LowerBack and LHipJoint, MVN's chest, which mocap21 has no joint for) it keeps their
  // own bending, and the canonical retarget of `keep` gives `keep` back exactly.
  const Motion& keep_can = own_can;  // with keep: the kept motion's own retarget
  std::vector<Eigen::Vector3d> keep_pos(nr), keep_can_pos(can.num_joints());
  std::vector<Eigen::Quaterniond> keep_rot(nr), keep_can_rot(can.num_joints());

  Motion out = Motion::Zero(canonical.num_frames, nr, canonical.frame_time);
  std::vector<Eigen::Vector3d> pos(nr);
  std::vector<Eigen::Quaterniond> world(nr);
  for (int f = 0; f < canonical.num_frames; ++f) {
    ForwardKinematicsFrame(can, canonical, f, can_pos.data(), can_rot.data());
    if (options.keep) {
      ForwardKinematicsFrame(sk, *options.keep, f, keep_pos.data(), keep_rot.data());
      ForwardKinematicsFrame(can, keep_can, f, keep_can_pos.data(), keep_can_rot.data());
    }
    for (int j = 0; j < nr; ++j) {
      const int p = sk.parents[j];
      const Eigen::Quaterniond parent = p < 0 ? Eigen::Quaterniond::Identity() : world[p];
      Eigen::Quaterniond& local = out.rotation(f, j);
      Eigen::Vector3d& t = out.translation(f, j);
      if (driver[j] >= 0) {
        const int c = driver[j];
        world[j] =
            options.keep
                ? (w * can_rot[c] * keep_can_rot[c].conjugate() * w.conjugate() * keep_rot[j])
                      .normalized()
                : (w * can_rot[c] * align[j]).normalized();
        local = (parent.conjugate() * world[j]).normalized();
      } else {
        local = options.keep ? options.keep->rotation(f, j) : Eigen::Quaterniond::Identity();
        world[j] = (parent * local).normalized();
      }
      t = options.keep ? options.keep->translation(f, j) : own.translation(0, j);
      pos[j] = p < 0 ? t : Eigen::Vector3d(pos[p] + world[p] * t);
    }
    // Move the carrier so that the hips land where the canonical root says (with keep: the kept
    // hips moved by the canonical root's change); the joints between them are rotated already,
    // so the hips move by exactly the carrier's shift.
    const Eigen::Vector3d target =
        options.keep
            ? Eigen::Vector3d(keep_pos[hips] +
                              w * (can_pos[mocap21::Hips] - keep_can_pos[mocap21::Hips]) / scale)
            : Eigen::Vector3d(w * can_pos[mocap21::Hips] / scale + lift);
    const Eigen::Vector3d delta = target - pos[hips];
    const int cp = sk.parents[carrier];
    out.translation(f, carrier) += cp < 0 ? delta : Eigen::Vector3d(world[cp].conjugate() * delta);
  }
  RigReport feet_report;
  if (!options.keep && options.level_feet)
    LevelFeet(canonical, sk, own, map, carrier, up, scale, &out, &feet_report);
  if (report) {
    *report = feet_report;
    report->preset = map.preset;
    report->rig_up = rr.source_up;
    report->alignment = rr.alignment;
    report->root_scale = 1.0 / scale;
    report->root_carrier = sk.names[carrier];
    for (int j = 0; j < nr; ++j) {
      if (sk.is_end_site[j]) continue;
      if (driver[j] >= 0)
        report->driven.push_back(sk.names[j] + " <- " + std::string(mocap21::kNames[driver[j]]));
      else
        report->kept.push_back(sk.names[j]);
    }
  }
  return MotionOnDocument(rig, out);
}

BvhDocument ResultOnRig(const Motion& result, const BvhDocument& rig, const BvhDocument* content,
                        const JointMap& map, RigReport* report) {
  RigOptions o;
  o.map = map;
  Motion kept;
  if (content) {
    Skeleton rs, cs;
    Motion rm, cm;
    ToSkeletonMotion(rig, &rs, &rm);
    ToSkeletonMotion(*content, &cs, &cm);
    if (cm.num_frames > 0 && SameSkeleton(rs, cs)) {
      kept = Resample(cm, result.fps());
      if (kept.num_frames != result.num_frames)
        throw Error("the content clip at " + std::to_string(result.fps()) + " fps has " +
                    std::to_string(kept.num_frames) + " frames, the result " +
                    std::to_string(result.num_frames));
      o.keep = &kept;
    }
  }
  BvhDocument doc = CanonicalToRig(result, rig, o, report);
  if (report) report->kept_content = o.keep != nullptr;
  // The rig file's precision, and at least 6 decimals, so that a rig written with 2 decimals in
  // metres does not round its clip to the centimetre.
  const int decimals = BvhValueDecimals(rig);
  if (decimals >= 0) RoundBvhValues(&doc, std::max(decimals, 6));
  return doc;
}

}  // namespace mocap
