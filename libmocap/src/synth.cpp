#include "mocap/synth.h"
#include "mocap/random.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "mocap/canonical.h"
#include "mocap/error.h"
#include "mocap/fk.h"
#include "mocap/rotation.h"

namespace mocap {

namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;
namespace J = mocap21;

using Rng = SplitMix64;

double Rad(double deg) { return DegToRad(deg); }
Quaterniond Rx(double a) { return Quaterniond(Eigen::AngleAxisd(a, Vector3d::UnitX())); }
Quaterniond Ry(double a) { return Quaterniond(Eigen::AngleAxisd(a, Vector3d::UnitY())); }
Quaterniond Rz(double a) { return Quaterniond(Eigen::AngleAxisd(a, Vector3d::UnitZ())); }

double Wrap(double a) {
  a = std::fmod(a + kPi, 2 * kPi);
  if (a < 0) a += 2 * kPi;
  return a - kPi;
}
// A smooth bump: 1 at phase c, falling to 0 at distance w (cos^2), periodic in 2 pi.
double Bump(double phase, double c, double w) {
  const double d = Wrap(phase - c);
  if (std::fabs(d) >= w) return 0.0;
  const double x = std::cos(d / w * kPi * 0.5);
  return x * x;
}

// Posture, tempo and amplitude of a style (angles in degrees; pitch positive = forward).
struct StyleParams {
  double tempo;         // gait or wave frequency multiplier
  double stride;        // hip swing multiplier
  double knee;          // knee lift multiplier
  double arm_swing;     // arm swing amplitude
  double hips_lean;     // trunk bent forward at the hips
  double spine, chest;  // spine and chest pitch
  double neck, head;    // neck and head pitch
  double shoulder_fwd;  // shoulders rounded forward (negative: pulled back)
  double shoulder_up;   // shrug
  double elbow;         // elbow bend
  double elbow_swing;   // extra elbow bend as the arm swings forward
  double sway;          // upper-body side-to-side sway
  double arm_out;       // arms away from the body
  double stance;        // feet apart (abduction)
  double wave_raise;    // wave: upper arm above horizontal
  double wave_amp;      // wave: forearm swing
};

StyleParams ParamsOf(const std::string& style) {
  // clang-format off
  //          tempo stride knee swing lean spine chest neck head shfwd shup elbow eswing sway out stance raise wamp
  if (style == "proud") return {1.00, 1.15, 1.00, 30, -2, -4, -7, -2, -10, -10,  0, 15, 12, 2, 12, 2,  50, 30};
  if (style == "sad")   return {0.78, 0.60, 0.55,  7,  2, 12, 14, 18,  22,  16, -5,  6,  2, 2,  5, 1, -25, 10};
  if (style == "tired") return {0.66, 0.55, 0.40,  5, 16,  8,  4,  6,   8,   8, -6, 10,  3, 7,  9, 3,  -5, 12};
  if (style == "angry") return {1.28, 1.10, 1.45, 42,  7,  3,  4, 14, -14,   6,  8, 85, 25, 2, 20, 5,  45, 38};
  // clang-format on
  throw UsageError("synth: unknown style '" + style + "' (want proud, sad, tired, angry)");
}

struct ContentParams {
  double cycle_hz;     // gait cycles per second (wave: waves per second)
  double hip_amp;      // degrees
  double knee_amp;     // swing knee flexion, degrees
  double knee_stance;  // stance knee flexion, degrees
  double lean;         // extra forward lean
  double elbow;        // extra elbow bend
  double arm;          // arm swing multiplier
  double yaw_rate;     // degrees per second (turn)
  bool wave = false;
};

ContentParams ContentOf(const std::string& content) {
  if (content == "walk") return {0.95, 22, 58, 6, 0, 0, 1.0, 0, false};
  if (content == "run") return {1.40, 36, 100, 22, 8, 55, 1.35, 0, false};
  if (content == "turn") return {0.90, 20, 55, 7, 0, 0, 0.9, 50, false};
  if (content == "wave") return {1.8, 0, 0, 4, 0, 0, 0, 0, true};
  throw UsageError("synth: unknown content '" + content + "' (want walk, run, wave, turn)");
}

std::uint64_t Mix(std::uint64_t seed, std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  Rng r(seed ^ (a * 0x100000001B3ull) ^ (b << 20) ^ (c << 40));
  r.Next();
  return r.Next();
}

int IndexOf(const std::vector<std::string>& v, const std::string& s) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (v[i] == s) return static_cast<int>(i);
  return -1;
}

}  // namespace

const std::vector<std::string>& SynthContents() {
  static const std::vector<std::string> v = {"walk", "run", "wave", "turn"};
  return v;
}
const std::vector<std::string>& SynthStyles() {
  static const std::vector<std::string> v = {"proud", "sad", "tired", "angry"};
  return v;
}

void SynthOptions::Validate() const {
  if (takes < 1 || takes > 1000) throw UsageError("synth: takes must be 1..1000");
  if (frames < 2 || frames > 100000) throw UsageError("synth: frames must be 2..100000");
  if (!(fps >= 1 && fps <= 1000)) throw UsageError("synth: fps must be 1..1000");
  for (const auto& c : contents)
    if (IndexOf(SynthContents(), c) < 0)
      throw UsageError("synth: unknown content '" + c + "' (want walk, run, wave, turn)");
  for (const auto& s : styles)
    if (IndexOf(SynthStyles(), s) < 0)
      throw UsageError("synth: unknown style '" + s + "' (want proud, sad, tired, angry)");
}

SynthClip SynthesizeClip(const std::string& content, const std::string& style, int take,
                         const SynthOptions& o) {
  o.Validate();
  StyleParams st = ParamsOf(style);
  const ContentParams ct = ContentOf(content);
  if (take < 1) throw UsageError("synth: take must be >= 1");
  Rng rng(Mix(o.seed, static_cast<std::uint64_t>(IndexOf(SynthContents(), content)) + 1,
              static_cast<std::uint64_t>(IndexOf(SynthStyles(), style)) + 1,
              static_cast<std::uint64_t>(take)));
  // Per-take variation: small next to the differences between styles.
  const double tempo = st.tempo * (1.0 + 0.06 * rng.Symmetric());
  const double amp = 1.0 + 0.08 * rng.Symmetric();
  const double posture = 2.0 * rng.Symmetric();  // degrees added to the trunk pitch
  const double head_var = 3.0 * rng.Symmetric();
  const double phase0 = 2 * kPi * rng.Uniform();
  const double yaw_rate = ct.yaw_rate * (1.0 + 0.15 * rng.Symmetric());
  const double arm_var = 1.0 + 0.12 * rng.Symmetric();

  const Skeleton sk = Mocap21Skeleton();
  SynthClip clip;
  clip.content = content;
  clip.style = style;
  clip.take = take;
  char name[256];
  std::snprintf(name, sizeof(name), "synth_%s_%s_%03d.bvh", content.c_str(), style.c_str(), take);
  clip.name = name;
  Motion m = Motion::Zero(o.frames, J::kCount, 1.0 / o.fps);
  for (int f = 0; f < o.frames; ++f)
    for (int j = 0; j < J::kCount; ++j) m.translation(f, j) = sk.offsets[j];

  const double lean = Rad(st.hips_lean + ct.lean + posture * 0.5);
  const double spine = Rad(st.spine + posture * 0.5);
  const double chest = Rad(st.chest);
  const double trunk = lean + spine + chest;
  // Supporting foot per frame for gaits (0 left, 1 right): the foot moving backward relative
  // to the body, i.e. from heel strike (hip most flexed) to toe-off; -1 = the lower foot.
  std::vector<int> support(static_cast<std::size_t>(o.frames), -1);
  for (int f = 0; f < o.frames; ++f) {
    const double t = f / o.fps;
    const double phi = 2 * kPi * ct.cycle_hz * tempo * t + phase0;
    auto set = [&](int j, const Quaterniond& q) { m.rotation(f, j) = q.normalized(); };
    if (!ct.wave) support[static_cast<std::size_t>(f)] = std::cos(phi) < 0 ? 0 : 1;
    const double yaw = Rad(yaw_rate) * t;
    const double sway = Rad(st.sway) * std::sin(phi);
    const double roll = Rad(2.0) * std::sin(phi) * (ct.wave ? 0.3 : 1.0);
    set(J::Hips, Ry(yaw) * Rx(lean) * Rz(roll));
    set(J::Spine, Rx(spine) * Rz(sway * 0.6 - roll * 0.5));
    set(J::Chest, Rx(chest) * Rz(sway * 0.4) * Ry(ct.wave ? 0.0 : Rad(4) * std::sin(phi)));
    set(J::Neck, Rx(Rad(st.neck)));
    set(J::Head, Rx(Rad(st.head + head_var)));

    // Legs.
    for (int side = 0; side < 2; ++side) {
      const bool left = side == 0;
      const double ph = left ? phi : phi + kPi;
      const int up = left ? J::LeftUpperLeg : J::RightUpperLeg;
      const double abd = Rad(st.stance) * (left ? 1 : -1);
      double flex, knee, ankle;
      if (ct.wave) {
        // Standing: a slow weight shift, knees soft.
        const double shift = std::sin(2 * kPi * 0.4 * tempo * t + phase0);
        flex = Rad(2 + 2 * shift * (left ? 1 : -1));
        knee = Rad(ct.knee_stance + 3 * shift * (left ? 1 : -1));
        ankle = flex - knee;
      } else {
        const double hip_amp = Rad(ct.hip_amp * st.stride * amp);
        flex = hip_amp * std::sin(ph) + Rad(ct.lean * 0.5);
        // Swing from toe-off (hip most extended, ph = -pi/2) to heel strike (ph = pi/2): the
        // knee flexes and straightens exactly at heel strike; in stance it yields a little at
        // mid-stance only. So the swing leg is the shorter one all through the swing and the
        // foot clears the floor until it lands.
        const double w = Wrap(ph);
        const double swing = std::fabs(w) < kPi / 2 ? std::cos(w) : 0.0;
        const double yield = Bump(ph, kPi, kPi / 2);
        knee = Rad(ct.knee_stance * yield + ct.knee_amp * st.knee * amp * swing * swing);
        const double push = Bump(ph, -0.6 * kPi, 0.35 * kPi);
        const double heel = Bump(ph, 0.5 * kPi, 0.3 * kPi);
        ankle = flex - knee + Rad(20 * push - 6 * heel);
      }
      set(up, Rx(-lean) * Rz(abd) * Rx(-flex));
      set(up + 1, Rx(knee));
      set(up + 2, Rx(ankle));
      set(up + 3, Rx(0));
    }

    // Arms.
    for (int side = 0; side < 2; ++side) {
      const bool left = side == 0;
      const double s = left ? 1.0 : -1.0;
      const int sh = left ? J::LeftShoulder : J::RightShoulder;
      set(sh, Ry(-s * Rad(st.shoulder_fwd)) * Rz(s * Rad(st.shoulder_up)));
      const double down = Rad(90 - st.arm_out);
      if (ct.wave && !left) {
        // The right arm waves: upper arm raised to the side and a little forward, forearm up,
        // swinging in the frontal plane.
        const double raise = Rad(st.wave_raise);
        const double w = 2 * kPi * ct.cycle_hz * tempo * t + phase0;
        set(sh + 1, Rx(-trunk) * Ry(Rad(25)) * Rz(-raise));
        const double e = -kPi / 2 + raise + Rad(st.wave_amp * amp * arm_var) * std::sin(w);
        set(sh + 2, Rz(e));
        set(sh + 3, Rz(Rad(10) * std::sin(w)));
        continue;
      }
      // Swing opposite to the leg of the same side; forward swing is a negative X rotation.
      const double swing_amp = Rad(st.arm_swing * ct.arm * amp * arm_var);
      const double swing = ct.wave ? 0.0 : swing_amp * std::sin(phi) * s;
      const double fwd = std::max(0.0, -swing);
      set(sh + 1, Rx(-trunk + swing) * Rz(-s * down));
      const double elbow =
          Rad(st.elbow + ct.elbow) + Rad(st.elbow_swing) * (swing_amp > 0 ? fwd / swing_amp : 0);
      set(sh + 2, Ry(-s * elbow));
      set(sh + 3, Rx(0));
    }
  }

  // Place the root: the supporting foot is planted (the root moves so that it stays put) and
  // the lowest sole point rests on the floor.
  const WorldPose rel = ForwardKinematics(sk, [&] {
    Motion z = m;
    for (int f = 0; f < z.num_frames; ++f) z.translation(f, 0) = Vector3d::Zero();
    return z;
  }());
  const double ankle_h = RestPositions(sk)[J::LeftFoot].y();
  const double toe_h = RestPositions(sk)[J::LeftToes].y();
  Vector3d root = Vector3d::Zero();
  int planted = -1;  // the joint planted at the previous frame
  for (int f = 0; f < o.frames; ++f) {
    double low[2];
    int anchor[2];
    for (int side = 0; side < 2; ++side) {
      const int a = side == 0 ? J::LeftFoot : J::RightFoot;
      const double ha = rel.position(f, a).y() - ankle_h;
      const double ht = rel.position(f, a + 1).y() - toe_h;
      low[side] = std::min(ha, ht);
      anchor[side] = ha <= ht ? a : a + 1;
    }
    const int given = support[static_cast<std::size_t>(f)];
    const int stance = given >= 0 ? given : (low[0] <= low[1] ? 0 : 1);
    // Between two frames the foot that was planted at the first stays put (a new support foot
    // is still finishing its swing during that step; anchoring it would jerk the body back).
    if (f > 0) {
      const Vector3d d = rel.position(f - 1, planted) - rel.position(f, planted);
      root.x() += d.x();
      root.z() += d.z();
    }
    planted = anchor[stance];
    // The supporting foot carries the body; the other lifts it only where it would otherwise go
    // through the floor.
    root.y() = -std::min(low[0], low[1]);
    m.translation(f, 0) = root;
  }
  clip.motion = std::move(m);
  return clip;
}

std::vector<SynthClip> Synthesize(const SynthOptions& o) {
  o.Validate();
  const auto& contents = o.contents.empty() ? SynthContents() : o.contents;
  const auto& styles = o.styles.empty() ? SynthStyles() : o.styles;
  std::vector<SynthClip> out;
  for (const auto& c : contents)
    for (const auto& s : styles)
      for (int t = 1; t <= o.takes; ++t) out.push_back(SynthesizeClip(c, s, t, o));
  return out;
}

}  // namespace mocap
