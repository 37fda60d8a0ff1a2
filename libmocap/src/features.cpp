#include "mocap/features.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "detail/pose_cache.h"
#include "mocap/canonical.h"
#include "mocap/error.h"
#include "mocap/fk.h"
#include "mocap/ik.h"
#include "mocap/ops.h"
#include "mocap/scene.h"

namespace mocap {
namespace {

using Eigen::Vector3d;

double Wrap(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}

// Rotation about +Y by h applied to (x, z): R(h) = [cos h, sin h; -sin h, cos h] on (x, z)
// such that R(h) (0, 0, 1) = (sin h, 0, cos h).
inline Vector3d TurnY(double c, double s, const Vector3d& p) {
  return Vector3d(c * p.x() + s * p.z(), p.y(), -s * p.x() + c * p.z());
}

void CheckSkeleton(const Skeleton& s, Layout layout) {
  LayoutTarget(layout);  // throws for a layout with no skeleton
  const bool pos = layout == Layout::Positions70;
  const int n = pos ? mocap21::kCount : mvn23::kCount;
  bool ok = s.num_joints() == n;
  for (int j = 0; ok && j < n; ++j)
    ok = s.names[j] == (pos ? mocap21::kNames[j] : mvn23::kNames[j]) &&
         s.parents[j] == (pos ? mocap21::kParents[j] : mvn23::kParents[j]);
  if (!ok)
    throw Error(std::string("features: the skeleton is not ") + (pos ? "mocap21" : "mvn23") +
                " (retarget first)");
}

void ExtractPositions(const Skeleton& skel, const Motion& m, const FeatureOptions& o,
                      FeatureClip* clip) {
  using namespace mocap21;
  const int nf = m.num_frames;
  const double fps = m.fps();
  const WorldPose& w = detail::ThreadWorldPose(detail::kFeatureCanonical, skel, m);
  // Facing per frame, smoothed.
  std::vector<Vector3d> facing(nf), smooth(nf);
  for (int f = 0; f < nf; ++f) {
    const Vector3d across = (w.position(f, LeftUpperLeg) - w.position(f, RightUpperLeg)) +
                            (w.position(f, LeftUpperArm) - w.position(f, RightUpperArm));
    Vector3d d(-across.z(), 0, across.x());
    const double len = d.norm();
    facing[f] = len > 1e-12 ? Vector3d(d / len) : Vector3d::UnitZ();
  }
  const double sigma = o.facing_sigma_s * fps;
  if (sigma > 1e-6 && nf > 1) {
    const int radius = std::max(1, static_cast<int>(std::ceil(3 * sigma)));
    std::vector<double> kernel(2 * radius + 1);
    for (int k = -radius; k <= radius; ++k)
      kernel[k + radius] = std::exp(-0.5 * k * k / (sigma * sigma));
    for (int f = 0; f < nf; ++f) {
      Vector3d s = Vector3d::Zero();
      for (int k = -radius; k <= radius; ++k) {
        const int g = std::clamp(f + k, 0, nf - 1);
        s += kernel[k + radius] * facing[g];
      }
      smooth[f] = s.norm() > 1e-12 ? Vector3d(s.normalized()) : facing[f];
    }
  } else {
    smooth = facing;
  }
  std::vector<double> heading(nf);
  for (int f = 0; f < nf; ++f) heading[f] = std::atan2(smooth[f].x(), smooth[f].z());

  clip->frames.resize(nf, kFeatureDims);
  clip->root_extra.resize(nf, 0);
  const int contact_joints[4] = {LeftFoot, LeftToes, RightFoot, RightToes};
  const double thresholds[4] = {o.contacts.foot_height, o.contacts.toes_height,
                                o.contacts.foot_height, o.contacts.toes_height};
  for (int f = 0; f < nf; ++f) {
    const Vector3d& hips = w.position(f, Hips);
    const Vector3d r(hips.x(), 0, hips.z());
    const double c = std::cos(heading[f]), s = std::sin(heading[f]);
    // Inverse turn: R(-h).
    auto put = [&](int k, double value) { clip->frames(f, k) = static_cast<float>(value); };
    for (int j = 0; j < kCount; ++j) {
      const Vector3d p = TurnY(c, -s, w.position(f, j) - r);
      put(3 * j, p.x());
      put(3 * j + 1, p.y());
      put(3 * j + 2, p.z());
    }
    const int g = f + 1 < nf ? f : std::max(0, f - 1);
    if (nf > 1) {
      const Vector3d& h0 = w.position(g, Hips);
      const Vector3d& h1 = w.position(g + 1, Hips);
      const double cg = std::cos(heading[g]), sg = std::sin(heading[g]);
      const Vector3d v = TurnY(cg, -sg, Vector3d(h1.x() - h0.x(), 0, h1.z() - h0.z())) * fps;
      put(positions70::kRootVelX, v.x());
      put(positions70::kRootVelZ, v.z());
      put(positions70::kTurn, Wrap(heading[g + 1] - heading[g]) * fps);
    } else {
      put(positions70::kRootVelX, 0);
      put(positions70::kRootVelZ, 0);
      put(positions70::kTurn, 0);
    }
    for (int k = 0; k < 4; ++k) {
      const int j = contact_joints[k];
      const int a = std::max(0, f - 1), b = std::min(nf - 1, f + 1);
      const double speed =
          b > a ? (w.position(b, j) - w.position(a, j)).norm() * fps / (b - a) : 0.0;
      const bool contact = speed < o.contacts.max_speed && w.position(f, j).y() < thresholds[k];
      put(positions70::kContactsBegin + k, contact ? 1.0 : 0.0);
    }
  }
  clip->start.x = w.position(0, Hips).x();
  clip->start.z = w.position(0, Hips).z();
  clip->start.heading = heading[0];
}

void ExtractEuler(const Skeleton& skel, const Motion& m, const FeatureOptions& o,
                  FeatureClip* clip) {
  (void)skel;
  const int nf = m.num_frames;
  const double fps = m.fps();
  clip->frames.resize(nf, kFeatureDims);
  clip->root_extra.resize(nf, 2);
  std::vector<Vector3d> prev(mvn23::kCount, Vector3d::Zero());
  for (int f = 0; f < nf; ++f) {
    clip->frames(f, 0) = static_cast<float>(m.translation(f, 0).y());
    for (int j = 0; j < mvn23::kCount; ++j) {
      const Vector3d e = f == 0 ? QuatToEuler(m.rotation(f, j), o.euler_order)
                                : QuatToEuler(m.rotation(f, j), o.euler_order, prev[j]);
      prev[j] = e;
      for (int k = 0; k < 3; ++k)
        clip->frames(f, 1 + 3 * j + k) = static_cast<float>(RadToDeg(e[k]));
    }
    const int g = f + 1 < nf ? f : std::max(0, f - 1);
    if (nf > 1) {
      const Vector3d d = (m.translation(g + 1, 0) - m.translation(g, 0)) * fps;
      clip->root_extra(f, 0) = static_cast<float>(d.x());
      clip->root_extra(f, 1) = static_cast<float>(d.z());
    } else {
      clip->root_extra.row(f).setZero();
    }
  }
  clip->start.x = m.translation(0, 0).x();
  clip->start.z = m.translation(0, 0).z();
  clip->start.heading = 0;
}

void CheckFrames(const FeatureMatrix& frames, double fps) {
  if (frames.cols() != kFeatureDims)
    throw Error("decode: frames have " + std::to_string(frames.cols()) + " columns, not 70");
  if (frames.rows() == 0) throw Error("decode: no frames");
  if (!frames.allFinite()) throw Error("decode: frames hold a non-finite value");
  if (!(fps > 0)) throw UsageError("decode: fps must be positive");
}

}  // namespace

std::string_view LayoutName(Layout layout) {
  switch (layout) {
    case Layout::Positions70:
      return "positions70";
    case Layout::Euler70:
      return "euler70";
    case Layout::Custom:
      break;
  }
  return "custom";
}

Layout ParseLayout(std::string_view name) {
  if (name == "positions70") return Layout::Positions70;
  if (name == "euler70") return Layout::Euler70;
  if (name == "custom") return Layout::Custom;
  throw UsageError("unknown layout '" + std::string(name) + "' (positions70, euler70, custom)");
}

int LayoutVersion(Layout) { return 1; }
bool HasSkeleton(Layout layout) { return layout != Layout::Custom; }
bool DecodesOntoAnyRig(Layout layout) {
  return HasSkeleton(layout) && LayoutTarget(layout) == RetargetTarget::Mocap21;
}
RetargetTarget LayoutTarget(Layout layout) {
  if (!HasSkeleton(layout))
    throw UsageError(
        "the custom layout has no skeleton: its features cannot be made from or "
        "decoded to a motion");
  return layout == Layout::Positions70 ? RetargetTarget::Mocap21 : RetargetTarget::Mvn23;
}
int RootExtraDims(Layout layout) { return layout == Layout::Euler70 ? 2 : 0; }

FeatureClip ExtractFeatureClip(const Skeleton& canonical, const Motion& motion,
                               const FeatureOptions& options) {
  CheckSkeleton(canonical, options.layout);
  if (motion.num_joints != canonical.num_joints()) throw Error("features: joint counts differ");
  if (motion.num_frames <= 0) throw Error("features: the motion has no frames");
  FeatureClip clip;
  clip.layout = options.layout;
  clip.fps = motion.fps();
  if (options.layout == Layout::Positions70)
    ExtractPositions(canonical, motion, options, &clip);
  else
    ExtractEuler(canonical, motion, options, &clip);
  return clip;
}

FeatureMatrix ExtractFeatures(const Skeleton& canonical, const Motion& motion,
                              const FeatureOptions& options) {
  return ExtractFeatureClip(canonical, motion, options).frames;
}

namespace {

// The world position of every mocap21 joint in every frame of positions70 features: the
// root-frame positions turned by the integrated heading, about the integrated root path.
std::vector<Vector3d> Positions70World(const FeatureMatrix& frames, double dt,
                                       const RootStart& start) {
  using namespace mocap21;
  const int nf = static_cast<int>(frames.rows());
  std::vector<Vector3d> pos(static_cast<std::size_t>(nf) * kCount);
  double h = start.heading, rx = start.x, rz = start.z;
  for (int f = 0; f < nf; ++f) {
    const double c = std::cos(h), s = std::sin(h);
    for (int j = 0; j < kCount; ++j) {
      // The root frame stands under the Hips, so their x and z are 0 by definition: a model's
      // value there is noise (the channels' std is 1 in the statistics, so training barely
      // sees it) and would tilt the pelvis, spine and legs when the bones are fitted.
      const bool under = j == Hips;
      const Vector3d local(under ? 0.0 : frames(f, 3 * j), frames(f, 3 * j + 1),
                           under ? 0.0 : frames(f, 3 * j + 2));
      pos[static_cast<std::size_t>(f) * kCount + j] = TurnY(c, s, local) + Vector3d(rx, 0, rz);
    }
    const Vector3d v = TurnY(
        c, s, Vector3d(frames(f, positions70::kRootVelX), 0, frames(f, positions70::kRootVelZ)));
    rx += v.x() * dt;
    rz += v.z() * dt;
    h += frames(f, positions70::kTurn) * dt;
  }
  return pos;
}

}  // namespace

Motion DecodeFeatures(const FeatureMatrix& frames, double fps, const FeatureOptions& options,
                      DecodeReport* report, const FeatureMatrix* root_extra,
                      const RootStart& start) {
  LayoutTarget(options.layout);  // throws for a layout with no skeleton
  CheckFrames(frames, fps);
  const int nf = static_cast<int>(frames.rows());
  const double dt = 1.0 / fps;
  if (report) *report = DecodeReport{};
  if (options.layout == Layout::Euler70) {
    if (root_extra && (root_extra->rows() != nf || root_extra->cols() != 2))
      throw Error("decode: euler70 root_extra must be frames x 2");
    const Skeleton skel = Mvn23Skeleton();
    Motion m = Motion::Zero(nf, mvn23::kCount, dt);
    double x = start.x, z = start.z;
    for (int f = 0; f < nf; ++f) {
      for (int j = 0; j < mvn23::kCount; ++j) {
        const Vector3d e(DegToRad(frames(f, 1 + 3 * j)), DegToRad(frames(f, 2 + 3 * j)),
                         DegToRad(frames(f, 3 + 3 * j)));
        m.rotation(f, j) = EulerToQuat(e, options.euler_order);
        m.translation(f, j) = skel.offsets[j];
      }
      m.translation(f, 0) = Vector3d(x, frames(f, 0), z);
      if (root_extra) {
        x += (*root_extra)(f, 0) * dt;
        z += (*root_extra)(f, 1) * dt;
      }
    }
    return m;
  }
  using namespace mocap21;
  const Skeleton skel = Mocap21Skeleton();
  const std::vector<Vector3d> pos = Positions70World(frames, dt, start);
  Motion m = FitMotionToPositions(skel, pos, nf, dt);
  if (const Motion* ref = options.twist_reference) {
    if (ref->num_frames != nf || ref->num_joints != kCount)
      throw Error("decode: the twist reference has " + std::to_string(ref->num_frames) +
                  " frames of " + std::to_string(ref->num_joints) + " joints, the clip " +
                  std::to_string(nf) + " of " + std::to_string(kCount));
    for (int f = 0; f < nf; ++f) {
      const std::size_t row = static_cast<std::size_t>(f) * kCount;
      FitPoseKeepingTwist(skel, &pos[row], &ref->rotations[row], &m.rotations[row], nullptr);
    }
  }
  if (options.reach_feet) ReachFeet(skel, &m, pos);
  if (report) {
    const WorldPose w = ForwardKinematics(skel, m);
    double sum = 0, worst = 0;
    for (std::size_t i = 0; i < pos.size(); ++i) {
      const double e = (w.positions[i] - pos[i]).norm();
      sum += e;
      worst = std::max(worst, e);
    }
    report->ik_mean_cm = 100 * sum / pos.size();
    report->ik_worst_cm = 100 * worst;
  }
  const Eigen::MatrixXf contacts = frames.middleCols(positions70::kContactsBegin, 4);
  if (report) {
    report->contact_frames = static_cast<int>((contacts.array() > 0.5f).count());
    report->slide_before_cm = FootSlidingCm(skel, m, contacts);
    report->slide_after_cm = report->slide_before_cm;
  }
  if (options.pin_feet) {
    FootPinOptions po;
    po.blend_frames = options.pin_blend_frames;
    po.max_correction = options.pin_max_correction;
    std::vector<Vector3d> reference;
    if (const FeatureMatrix* r = options.pin_reference) {
      if (r->rows() != nf || r->cols() != frames.cols())
        throw Error("decode: the pin reference has " + std::to_string(r->rows()) + " x " +
                    std::to_string(r->cols()) + " features, the clip " + std::to_string(nf) +
                    " x " + std::to_string(frames.cols()));
      reference = Positions70World(*r, dt, start);
      po.reference = &reference;
    }
    FootPinReport pr;
    PinFeet(skel, &m, contacts, po, &pr);
    if (report) report->slide_after_cm = pr.slide_after_cm;
  }
  return m;
}

Motion DecodeFeatureClip(const FeatureClip& clip, const FeatureOptions& options,
                         DecodeReport* report) {
  if (clip.layout != options.layout) throw UsageError("decode: clip and options layouts differ");
  return DecodeFeatures(
      clip.frames, clip.fps, options, report,
      clip.layout == Layout::Euler70 && clip.root_extra.size() > 0 ? &clip.root_extra : nullptr,
      clip.start);
}

Motion ToCanonical(const Skeleton& source, const Motion& motion, const PipelineOptions& options,
                   RetargetReport* report) {
  RetargetOptions ro = options.retarget;
  ro.target = LayoutTarget(options.features.layout);
  if (!ro.map.source.empty() && ro.map.target != ro.target)
    throw UsageError("the joint map is for " + std::string(RetargetTargetName(ro.map.target)) +
                     ", layout " + std::string(LayoutName(options.features.layout)) + " needs " +
                     std::string(RetargetTargetName(ro.target)));
  Motion m = Retarget(source, motion, ro, report);
  if (options.fps > 0 && std::abs(options.fps - m.fps()) > 1e-6 * options.fps)
    m = Resample(m, options.fps);
  return m;
}

FeatureClip MotionToFeatures(const Skeleton& source, const Motion& motion,
                             const PipelineOptions& options, RetargetReport* report,
                             Motion* canonical) {
  Motion m = ToCanonical(source, motion, options, report);
  FeatureClip clip = ExtractFeatureClip(TargetSkeleton(LayoutTarget(options.features.layout)), m,
                                        options.features);
  if (canonical) *canonical = std::move(m);
  return clip;
}

FeatureClip DocumentToFeatures(const BvhDocument& doc, const PipelineOptions& options,
                               RetargetReport* report, Motion* canonical) {
  Skeleton s;
  Motion m;
  ToSkeletonMotion(doc, &s, &m);
  return MotionToFeatures(s, m, options, report, canonical);
}

FeatureClip BvhToFeatures(const std::string& path, const PipelineOptions& options,
                          RetargetReport* report) {
  return DocumentToFeatures(ReadMotionFile(path), options, report);
}

Motion FeaturesToMotion(const FeatureClip& clip, const FeatureOptions& options,
                        DecodeReport* report) {
  return DecodeFeatureClip(clip, options, report);
}

double FootSlidingCm(const Skeleton& skel, const Motion& m, const Eigen::MatrixXf& contacts) {
  using namespace mocap21;
  if (contacts.rows() != m.num_frames || contacts.cols() != 4)
    throw Error("foot sliding: contacts must be frames x 4");
  const int joints[4] = {LeftFoot, LeftToes, RightFoot, RightToes};
  std::vector<Vector3d> a(skel.num_joints()), b(skel.num_joints());
  std::vector<Eigen::Quaterniond> ra(skel.num_joints()), rb(skel.num_joints());
  double sum = 0;
  int count = 0;
  for (int f = 0; f + 1 < m.num_frames; ++f) {
    bool any = false;
    for (int k = 0; k < 4; ++k) any = any || (contacts(f, k) > 0.5f && contacts(f + 1, k) > 0.5f);
    if (!any) continue;
    ForwardKinematicsFrame(skel, m, f, a.data(), ra.data());
    ForwardKinematicsFrame(skel, m, f + 1, b.data(), rb.data());
    for (int k = 0; k < 4; ++k)
      if (contacts(f, k) > 0.5f && contacts(f + 1, k) > 0.5f) {
        const Vector3d d = b[joints[k]] - a[joints[k]];
        sum += std::hypot(d.x(), d.z());
        ++count;
      }
  }
  return count ? 100 * sum / count : 0.0;
}

}  // namespace mocap

namespace mocap {

RoundTripReport RoundTrip(const Skeleton& source, const Motion& motion,
                          const PipelineOptions& options, RetargetReport* retarget) {
  const Layout layout = options.features.layout;
  const Skeleton skel = TargetSkeleton(LayoutTarget(layout));
  const Motion input = ToCanonical(source, motion, options, retarget);
  const FeatureClip clip = ExtractFeatureClip(skel, input, options.features);
  FeatureOptions unpinned = options.features;
  unpinned.pin_feet = false;
  DecodeReport dr;
  const Motion free = DecodeFeatureClip(clip, unpinned, &dr);
  const Motion decoded = options.features.pin_feet && layout == Layout::Positions70
                             ? DecodeFeatureClip(clip, options.features, &dr)
                             : free;
  const WorldPose a = ForwardKinematics(skel, input);
  const WorldPose b = ForwardKinematics(skel, decoded);
  const WorldPose c = ForwardKinematics(skel, free);
  RoundTripReport r;
  r.layout = layout;
  r.frames = input.num_frames;
  r.fps = input.fps();
  double sum = 0, sum_free = 0;
  r.worst_cm = -1;
  for (int f = 0; f < input.num_frames; ++f)
    for (int j = 0; j < skel.num_joints(); ++j) {
      const double e = 100 * (a.position(f, j) - b.position(f, j)).norm();
      const double e_free = 100 * (a.position(f, j) - c.position(f, j)).norm();
      sum += e;
      sum_free += e_free;
      r.worst_unpinned_cm = std::max(r.worst_unpinned_cm, e_free);
      if (e > r.worst_cm) {
        r.worst_cm = e;
        r.worst_joint = skel.names[j];
        r.worst_frame = f;
      }
    }
  const double n = static_cast<double>(input.num_frames) * skel.num_joints();
  r.mean_cm = sum / n;
  r.mean_unpinned_cm = sum_free / n;
  if (layout == Layout::Positions70) {
    const Eigen::MatrixXf contacts = clip.frames.middleCols(positions70::kContactsBegin, 4);
    r.slide_input_cm = FootSlidingCm(skel, input, contacts);
    r.slide_before_cm = dr.slide_before_cm;
    r.slide_after_cm = dr.slide_after_cm;
    r.contact_frames = dr.contact_frames;
  }
  return r;
}

SkatingReport FootSkating(const Skeleton& skel, const Motion& m, const SkatingOptions& o) {
  using namespace mocap21;
  SkatingReport r;
  if (m.num_frames < 2) return r;
  if (!(m.fps() > 0)) throw Error("foot skating: the motion has no frame rate");
  const WorldPose pose = ForwardKinematics(skel, m);
  const double step = o.speed_m_per_s / m.fps();
  for (int j : {LeftFoot, LeftToes, RightFoot, RightToes}) {
    double lowest = std::numeric_limits<double>::infinity();
    for (int f = 0; f < m.num_frames; ++f) lowest = std::min(lowest, pose.position(f, j).y());
    auto contact = [&](int f) { return pose.position(f, j).y() - lowest <= o.height_m; };
    for (int f = 1; f < m.num_frames; ++f) {
      if (!contact(f) || !contact(f - 1)) continue;
      ++r.contact_pairs;
      const Vector3d d = pose.position(f, j) - pose.position(f - 1, j);
      if (std::hypot(d.x(), d.z()) > step) ++r.skating_pairs;
    }
  }
  return r;
}

namespace {
double ContactWeight(double c) { return std::clamp((c - 0.3) / 0.4, 0.0, 1.0); }
}  // namespace

void RootFromStance(float* x, int n, double fps) {
  using namespace mocap21;
  constexpr int kDims = 70, kVel = positions70::kRootVelX, kTurn = positions70::kTurn,
                kContact = positions70::kContactsBegin;
  if (n < 2) return;
  if (!(fps > 0)) throw UsageError("RootFromStance: fps must be positive");
  const int joints[4] = {LeftFoot, LeftToes, RightFoot, RightToes};
  // Stance velocities and their weights, then a 5-frame weighted mean: a decoder's foot
  // positions jitter a little from frame to frame, and the root should not.
  std::vector<double> sx(n, 0.0), sz(n, 0.0), sw(n, 0.0);
  for (int f = 0; f + 1 < n; ++f) {
    const float* a = x + static_cast<std::ptrdiff_t>(f) * kDims;
    const float* b = a + kDims;
    const double dh = a[kTurn] / fps, c = std::cos(dh), s = std::sin(dh);
    for (int k = 0; k < 4; ++k) {
      const double w = ContactWeight(std::min(a[kContact + k], b[kContact + k]));
      if (w <= 0) continue;
      const int j = 3 * joints[k];
      const Vector3d turned = TurnY(c, s, Vector3d(b[j], b[j + 1], b[j + 2]));  // R(dh) l_{f+1}
      sx[f] += w * (a[j] - turned.x()) * fps;
      sz[f] += w * (a[j + 2] - turned.z()) * fps;
      sw[f] += w;
    }
  }
  for (int f = 0; f + 1 < n; ++f) {
    if (sw[f] <= 0) continue;
    double vx = 0, vz = 0, w_sum = 0;
    for (int d = -2; d <= 2; ++d) {
      const int h = f + d;
      if (h < 0 || h + 1 >= n) continue;
      vx += sx[h];
      vz += sz[h];
      w_sum += sw[h];
    }
    float* a = x + static_cast<std::ptrdiff_t>(f) * kDims;
    const double share = std::min(1.0, sw[f]);
    a[kVel] = static_cast<float>(share * vx / w_sum + (1 - share) * a[kVel]);
    a[kVel + 1] = static_cast<float>(share * vz / w_sum + (1 - share) * a[kVel + 1]);
  }
  float* last = x + static_cast<std::ptrdiff_t>(n - 1) * kDims;
  last[kVel] = last[kVel - kDims];
  last[kVel + 1] = last[kVel + 1 - kDims];
}

std::vector<float> RetimePositions70(const std::vector<float>& clip, int frames, double factor,
                                     int* out_frames) {
  if (!(factor > 0) || !std::isfinite(factor)) throw UsageError("retime: factor must be > 0");
  if (frames < 1 || clip.size() != static_cast<std::size_t>(frames) * kFeatureDims)
    throw UsageError("retime: want frames x " + std::to_string(kFeatureDims) + " values");
  if (factor == 1.0) {
    *out_frames = frames;
    return clip;
  }
  // As Resample counts them: rounded frame times allowed for.
  const int n = std::max(1, static_cast<int>(std::floor(frames * factor * (1 + 1e-5) + 1e-9)));
  std::vector<float> out(static_cast<std::size_t>(n) * kFeatureDims);
  const int last = frames - 1;
  for (int i = 0; i < n; ++i) {
    const double t = std::min<double>(last, i / factor);
    const int f0 = std::min(last, static_cast<int>(std::floor(t + 1e-9)));
    const int f1 = std::min(last, f0 + 1);
    const double u = std::max(0.0, t - f0);
    const float* a = clip.data() + static_cast<std::size_t>(f0) * kFeatureDims;
    const float* b = clip.data() + static_cast<std::size_t>(f1) * kFeatureDims;
    float* o = out.data() + static_cast<std::size_t>(i) * kFeatureDims;
    for (int k = 0; k < kFeatureDims; ++k) {
      const double v = (1 - u) * a[k] + u * b[k];
      if (k >= positions70::kContactsBegin)
        o[k] = u < 0.5 ? a[k] : b[k];
      else if (k >= positions70::kRootVelX)
        o[k] = static_cast<float>(v / factor);
      else
        o[k] = static_cast<float>(v);
    }
  }
  *out_frames = n;
  return out;
}

}  // namespace mocap
