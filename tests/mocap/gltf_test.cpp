// glTF export: the file is read back with tinygltf and evaluated by this test's own glTF
// semantics (node hierarchy, TRS, samplers with STEP / LINEAR and a slerp that does not fix
// signs, skinning with the file's inverse bind matrices), then compared with libmocap's
// forward kinematics of the source: within 0.1 mm after units and axes.
#include "mocap/gltf.h"

#include <gtest/gtest.h>
#include <tiny_gltf.h>
#include <nlohmann/json.hpp>
#include <sstream>

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "mocap/bvh.h"
#include "mocap/error.h"
#include "mocap/fk.h"
#include "mocap/io.h"
#include "mocap/ops.h"
#include "mocap/retarget.h"
#include "mocap/rotation.h"
#include "support/test_support.h"

namespace {

using Eigen::Affine3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;
namespace fs = std::filesystem;

constexpr double kTol = 1e-4;  // 0.1 mm, in metres

// ---- reading accessors -------------------------------------------------------------------

std::vector<float> ReadFloats(const tinygltf::Model& m, int accessor, int* components) {
  const tinygltf::Accessor& a = m.accessors.at(accessor);
  EXPECT_EQ(a.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
  const int n = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type));
  const tinygltf::BufferView& v = m.bufferViews.at(a.bufferView);
  const std::size_t stride = v.byteStride ? v.byteStride : n * sizeof(float);
  const unsigned char* base = m.buffers.at(v.buffer).data.data() + v.byteOffset + a.byteOffset;
  std::vector<float> out(a.count * n);
  for (std::size_t i = 0; i < a.count; ++i) std::memcpy(&out[i * n], base + i * stride, n * 4);
  if (components) *components = n;
  return out;
}

std::vector<int> ReadInts(const tinygltf::Model& m, int accessor) {
  const tinygltf::Accessor& a = m.accessors.at(accessor);
  const int n = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type));
  const int size = tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(a.componentType));
  const tinygltf::BufferView& v = m.bufferViews.at(a.bufferView);
  const std::size_t stride = v.byteStride ? v.byteStride : static_cast<std::size_t>(n * size);
  const unsigned char* base = m.buffers.at(v.buffer).data.data() + v.byteOffset + a.byteOffset;
  std::vector<int> out(a.count * n);
  for (std::size_t i = 0; i < a.count; ++i)
    for (int c = 0; c < n; ++c) {
      const unsigned char* p = base + i * stride + c * size;
      std::uint32_t x = 0;
      std::memcpy(&x, p, static_cast<std::size_t>(size));
      out[i * n + c] = static_cast<int>(x);
    }
  return out;
}

// ---- evaluating the file -----------------------------------------------------------------

// A slerp that takes the keys as they are: a sign flip between keys shows as a long way round.
Quaterniond RawSlerp(const Quaterniond& a, const Quaterniond& b, double u) {
  // The angle between the 4-vectors, well-conditioned near 0 (unlike acos of the dot).
  const double th =
      2 * std::atan2((a.coeffs() - b.coeffs()).norm(), (a.coeffs() + b.coeffs()).norm());
  Quaterniond q;
  if (th < 1e-6) {
    q.coeffs() = ((1 - u) * a.coeffs() + u * b.coeffs()).normalized();
    return q;
  }
  const double wa = std::sin((1 - u) * th) / std::sin(th), wb = std::sin(u * th) / std::sin(th);
  q.coeffs() = wa * a.coeffs() + wb * b.coeffs();
  return q;
}

struct Evaluator {
  const tinygltf::Model& m;
  std::vector<int> parent;

  explicit Evaluator(const tinygltf::Model& model) : m(model) {
    parent.assign(m.nodes.size(), -1);
    for (std::size_t i = 0; i < m.nodes.size(); ++i)
      for (int c : m.nodes[i].children) parent.at(c) = static_cast<int>(i);
  }

  // World transforms of every node at time t of animation `anim` (-1: node defaults).
  std::vector<Affine3d> World(int anim, double t) const {
    const std::size_t n = m.nodes.size();
    std::vector<Vector3d> tr(n, Vector3d::Zero());
    std::vector<Quaterniond> rot(n, Quaterniond::Identity());
    for (std::size_t i = 0; i < n; ++i) {
      const auto& node = m.nodes[i];
      EXPECT_TRUE(node.matrix.empty()) << "node " << node.name << " has a matrix";
      if (node.translation.size() == 3)
        tr[i] = Vector3d(node.translation[0], node.translation[1], node.translation[2]);
      if (node.rotation.size() == 4)
        rot[i] =
            Quaterniond(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
      EXPECT_TRUE(node.scale.empty());
    }
    if (anim >= 0) {
      const auto& a = m.animations.at(anim);
      for (const auto& ch : a.channels) {
        const auto& s = a.samplers.at(ch.sampler);
        const std::vector<float> times = ReadFloats(m, s.input, nullptr);
        int nc = 0;
        const std::vector<float> out = ReadFloats(m, s.output, &nc);
        std::size_t k = 0;
        double u = 0;
        if (t >= times.back()) {
          k = times.size() - 1;
        } else if (t > times.front()) {
          k = static_cast<std::size_t>(std::upper_bound(times.begin(), times.end(), t) -
                                       times.begin()) -
              1;
          u = (t - times[k]) / (times[k + 1] - times[k]);
        }
        if (s.interpolation == "STEP") u = 0;
        const std::size_t k1 = std::min(k + 1, times.size() - 1);
        if (ch.target_path == "translation") {
          const Vector3d a0(out[k * 3], out[k * 3 + 1], out[k * 3 + 2]);
          const Vector3d a1(out[k1 * 3], out[k1 * 3 + 1], out[k1 * 3 + 2]);
          tr[ch.target_node] = (1 - u) * a0 + u * a1;
        } else if (ch.target_path == "rotation") {
          const Quaterniond q0(out[k * 4 + 3], out[k * 4], out[k * 4 + 1], out[k * 4 + 2]);
          const Quaterniond q1(out[k1 * 4 + 3], out[k1 * 4], out[k1 * 4 + 1], out[k1 * 4 + 2]);
          rot[ch.target_node] = u == 0 ? q0 : RawSlerp(q0, q1, u);
        } else {
          ADD_FAILURE() << "unexpected target path " << ch.target_path;
        }
      }
    }
    std::vector<Affine3d> world(n);
    std::vector<bool> done(n, false);
    // Parents may come after children in a glTF file; resolve by walking up.
    for (std::size_t i = 0; i < n; ++i) {
      std::vector<int> chain;
      for (int j = static_cast<int>(i); j >= 0 && !done[j]; j = parent[j]) chain.push_back(j);
      for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
        Affine3d local = Affine3d::Identity();
        local.translate(tr[*it]).rotate(rot[*it].normalized());
        world[*it] = parent[*it] >= 0 ? world[parent[*it]] * local : local;
        done[*it] = true;
      }
    }
    return world;
  }
};

tinygltf::Model LoadGlb(const std::string& bytes) {
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  const bool ok = loader.LoadBinaryFromMemory(&model, &err, &warn,
                                              reinterpret_cast<const unsigned char*>(bytes.data()),
                                              static_cast<unsigned int>(bytes.size()));
  EXPECT_TRUE(ok) << err;
  EXPECT_TRUE(warn.empty()) << warn;
  return model;
}

tinygltf::Model LoadFile(const std::string& path) {
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  std::string ext = fs::path(path).extension().string();
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  const bool ok = ext == ".glb" ? loader.LoadBinaryFromFile(&model, &err, &warn, path)
                                : loader.LoadASCIIFromFile(&model, &err, &warn, path);
  EXPECT_TRUE(ok) << err;
  return model;
}

// ---- the truth: libmocap FK in glTF space -------------------------------------------------

struct Truth {
  const mocap::Skeleton& skel;
  const mocap::GltfOptions& opt;
  // World position and rotation of every joint, in glTF space, for the source motion `m`.
  void Frame(const mocap::Motion& m, int f, std::vector<Vector3d>* pos,
             std::vector<Quaterniond>* rot) const {
    pos->resize(skel.num_joints());
    rot->resize(skel.num_joints());
    mocap::ForwardKinematicsFrame(skel, m, f, pos->data(), rot->data());
    for (int j = 0; j < skel.num_joints(); ++j) {
      (*pos)[j] = opt.orientation * (opt.units_to_metres * (*pos)[j]);
      (*rot)[j] = opt.orientation * (*rot)[j];
    }
  }
};

// Local transforms halfway (u) between frames f and f + 1, interpolated the way glTF LINEAR
// means (slerp of local rotations, here Eigen's shortest-path slerp; lerp of translations).
mocap::Motion Between(const mocap::Motion& m, int f, double u) {
  mocap::Motion out = mocap::Motion::Zero(1, m.num_joints, m.frame_time);
  for (int j = 0; j < m.num_joints; ++j) {
    out.rotation(0, j) = m.rotation(f, j).normalized().slerp(u, m.rotation(f + 1, j).normalized());
    out.translation(0, j) = (1 - u) * m.translation(f, j) + u * m.translation(f + 1, j);
  }
  return out;
}

// Checks the structure and every joint position at several times against FK; returns the
// worst position error (metres).
double CheckExport(const tinygltf::Model& model, const mocap::Skeleton& skel,
                   const std::vector<mocap::GltfClip>& clips, const mocap::GltfOptions& opt) {
  const int nj = skel.num_joints();
  EXPECT_GE(model.nodes.size(), static_cast<std::size_t>(nj));
  for (int j = 0; j < nj; ++j) EXPECT_EQ(model.nodes[j].name, skel.names[j]);
  EXPECT_EQ(model.animations.size(), clips.size());
  EXPECT_EQ(model.scenes.size(), 1u);
  Evaluator ev(model);
  const Truth truth{skel, opt};
  double worst = 0;
  std::vector<Vector3d> pos;
  std::vector<Quaterniond> rot;

  // The skeleton root(s) in the scene: every joint's top ancestor is a scene node.
  for (int j = 0; j < nj; ++j) {
    int top = j;
    while (ev.parent[top] >= 0) top = ev.parent[top];
    const auto& sn = model.scenes[0].nodes;
    EXPECT_NE(std::find(sn.begin(), sn.end(), top), sn.end()) << skel.names[j];
  }

  // Skin: every joint in order, IBM = inverse of the rest world transform (column-major).
  const bool has_skin = !model.skins.empty();
  EXPECT_EQ(has_skin, opt.mesh);
  std::vector<Eigen::Matrix4d> ibm(nj);
  if (has_skin) {
    const auto& skin = model.skins[0];
    EXPECT_EQ(skin.joints.size(), static_cast<std::size_t>(nj));
    for (int j = 0; j < nj; ++j) EXPECT_EQ(skin.joints[j], j);
    const std::vector<float> m16 = ReadFloats(model, skin.inverseBindMatrices, nullptr);
    const std::vector<Affine3d> rest = ev.World(-1, 0);
    for (int j = 0; j < nj; ++j) {
      Eigen::Matrix4d m;
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) m(r, c) = m16[j * 16 + c * 4 + r];  // column-major
      ibm[j] = m;
      EXPECT_EQ(m.row(3), Eigen::RowVector4d(0, 0, 0, 1));
      EXPECT_LT((rest[j].matrix() * m - Eigen::Matrix4d::Identity()).cwiseAbs().maxCoeff(), 1e-5)
          << "IBM of " << skel.names[j] << " is not the inverse of its rest world transform";
    }
  }

  for (std::size_t c = 0; c < clips.size(); ++c) {
    const mocap::Motion& m = clips[c].motion;
    const auto& anim = model.animations[c];
    if (!clips[c].name.empty()) {
      EXPECT_EQ(anim.name, clips[c].name);
    }
    // Every sampler: declared interpolation, times from frame time with min/max, unit and
    // sign-continuous quaternions.
    for (const auto& ch : anim.channels) {
      const auto& s = anim.samplers[ch.sampler];
      EXPECT_EQ(s.interpolation,
                opt.interpolation == mocap::GltfInterpolation::kStep ? "STEP" : "LINEAR");
      const auto& in = model.accessors[s.input];
      EXPECT_EQ(in.minValues.size(), 1u);
      EXPECT_EQ(in.maxValues.size(), 1u);
      if (in.minValues.size() != 1 || in.maxValues.size() != 1) continue;
      // One key a frame, or two at the clip's ends for a channel that holds one value.
      if (in.count == 2 && m.num_frames > 2) {
        int width = 0;
        const std::vector<float> v = ReadFloats(model, s.output, &width);
        EXPECT_EQ(v.size(), static_cast<std::size_t>(2 * width));
        if (v.size() == static_cast<std::size_t>(2 * width)) {
          for (int k = 0; k < width; ++k) EXPECT_EQ(v[k], v[width + k]) << "two keys, one value";
        }
      } else {
        EXPECT_EQ(in.count, static_cast<std::size_t>(m.num_frames));
      }
      const std::vector<float> times = ReadFloats(model, s.input, nullptr);
      EXPECT_EQ(in.minValues[0], times.front());
      EXPECT_EQ(in.maxValues[0], times.back());
      EXPECT_NEAR(times.back(), (m.num_frames - 1) * m.frame_time, 1e-4);
      if (ch.target_path == "rotation") {
        const std::vector<float> q = ReadFloats(model, s.output, nullptr);
        for (std::size_t k = 0; k < in.count; ++k) {
          const Eigen::Vector4d v(q[4 * k], q[4 * k + 1], q[4 * k + 2], q[4 * k + 3]);
          EXPECT_NEAR(v.norm(), 1.0, 1e-6);
          if (k > 0) {
            const Eigen::Vector4d p(q[4 * k - 4], q[4 * k - 3], q[4 * k - 2], q[4 * k - 1]);
            EXPECT_GE(v.dot(p), 0.0) << "sign flip between keys " << k - 1 << " and " << k;
          }
        }
      }
    }
    // Joint positions at key times spread over the clip, and between keys.
    const int nf = m.num_frames;
    std::vector<int> frames = {0, nf - 1, nf / 2, nf / 3, (2 * nf) / 3, std::min(1, nf - 1)};
    // Key times as the file stores them (float), so STEP lands on the key, not just before.
    auto key_time = [&](int f) {
      return static_cast<double>(static_cast<float>(f * m.frame_time));
    };
    for (int f : frames) {
      const std::vector<Affine3d> w = ev.World(static_cast<int>(c), key_time(f));
      truth.Frame(m, f, &pos, &rot);
      for (int j = 0; j < nj; ++j) {
        const double e = (w[j].translation() - pos[j]).norm();
        if (e > kTol)
          ADD_FAILURE() << "key f=" << f << " joint " << skel.names[j] << " err " << e << " pos "
                        << pos[j].transpose();
        worst = std::max(worst, e);
      }
    }
    if (nf >= 2) {
      for (int f : {0, nf / 2 - 1, nf - 2}) {
        if (f < 0) continue;
        const double u = 0.37;
        const double t = (f + u) * m.frame_time;
        const std::vector<Affine3d> w = ev.World(static_cast<int>(c), t);
        if (opt.interpolation == mocap::GltfInterpolation::kStep) {
          truth.Frame(m, f, &pos, &rot);
        } else {
          const mocap::Motion mid = Between(m, f, u);
          truth.Frame(mid, 0, &pos, &rot);
        }
        for (int j = 0; j < nj; ++j) {
          const double e = (w[j].translation() - pos[j]).norm();
          if (e > kTol)
            ADD_FAILURE() << "mid f=" << f << " joint " << skel.names[j] << " err " << e;
          worst = std::max(worst, e);
        }
      }
    }
    // Skinning: every body vertex, moved by its joint's matrix (world * IBM), must sit where
    // the source's FK puts that point of the bone.
    if (has_skin) {
      const auto& prim = model.meshes.at(0).primitives.at(0);
      int n3 = 0;
      const std::vector<float> vp = ReadFloats(model, prim.attributes.at("POSITION"), &n3);
      const std::vector<int> vj = ReadInts(model, prim.attributes.at("JOINTS_0"));
      const std::vector<float> vw = ReadFloats(model, prim.attributes.at("WEIGHTS_0"), nullptr);
      const int f = nf / 2;
      const std::vector<Affine3d> w = ev.World(static_cast<int>(c), key_time(f));
      truth.Frame(m, f, &pos, &rot);
      std::vector<Vector3d> rest_pos = mocap::RestPositions(skel);
      for (auto& p : rest_pos) p = opt.orientation * (opt.units_to_metres * p);
      for (std::size_t v = 0; v < vp.size() / 3; ++v) {
        const Eigen::Vector4d x(vp[3 * v], vp[3 * v + 1], vp[3 * v + 2], 1.0);
        Eigen::Vector4d skinned = Eigen::Vector4d::Zero();
        double wsum = 0;
        for (int k = 0; k < 4; ++k) {
          const double wt = vw[4 * v + k];
          wsum += wt;
          if (wt > 0) skinned += wt * (w[vj[4 * v + k]].matrix() * ibm[vj[4 * v + k]] * x);
        }
        EXPECT_NEAR(wsum, 1.0, 1e-6);
        const int j = vj[4 * v];
        const Vector3d expect =
            pos[j] + rot[j] * opt.orientation.conjugate() * (x.head<3>() - rest_pos[j]);
        worst = std::max(worst, (skinned.head<3>() - expect).norm());
      }
    }
  }
  return worst;
}

// ---- hand-built cases --------------------------------------------------------------------

// A small body with two roots (a person and a prop), End Sites, translation on a non-root.
mocap::Skeleton Body() {
  mocap::Skeleton s;
  s.Add("Hips", -1, Vector3d(0, 90, 0));
  s.Add("Spine", 0, Vector3d(0, 20, 0));
  s.Add("Head", 1, Vector3d(0, 30, 5));
  s.Add("Head_end", 2, Vector3d(0, 15, 0), true);
  s.Add("LeftLeg", 0, Vector3d(10, -5, 0));
  s.Add("LeftFoot", 4, Vector3d(0, -80, 0));
  s.Add("LeftFoot_end", 5, Vector3d(0, 0, 15), true);
  s.Add("RightLeg", 0, Vector3d(-10, -5, 0));
  s.Add("RightFoot", 7, Vector3d(0, -80, 0));
  s.Add("RightFoot_end", 8, Vector3d(0, 0, 15), true);
  s.Add("Prop", -1, Vector3d(50, 0, 0));
  s.Add("Prop_end", 10, Vector3d(0, 30, 0), true);
  return s;
}

// Random but smooth motion, with deliberate sign flips of the stored quaternions, turns over
// 180 degrees in total, a moving root, and a stretching Spine.
mocap::Motion BodyMotion(const mocap::Skeleton& s, int frames, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(-1, 1);
  mocap::Motion m = mocap::Motion::Zero(frames, s.num_joints(), 1.0 / 30);
  std::vector<Vector3d> axis(s.num_joints());
  for (auto& a : axis) a = Vector3d(uni(rng), uni(rng), uni(rng)).normalized();
  for (int f = 0; f < frames; ++f) {
    for (int j = 0; j < s.num_joints(); ++j) {
      m.translation(f, j) = s.offsets[j];
      if (s.is_end_site[j]) continue;
      const double angle = 1.2 * std::sin(0.11 * f + j) + (j == 0 ? 0.05 * f : 0.0);
      Quaterniond q(Eigen::AngleAxisd(angle, axis[j]));
      if ((f + j) % 3 == 0) q.coeffs() = -q.coeffs();  // same rotation, other sign
      m.rotation(f, j) = q;
    }
    m.translation(f, 0) = Vector3d(3.0 * f, 90 + 5 * std::sin(0.2 * f), -2.0 * f);
    m.translation(f, 1) = s.offsets[1] * (1.0 + 0.1 * std::sin(0.3 * f));
  }
  return m;
}

std::string TempFile(const std::string& dir, const std::string& name) { return dir + "/" + name; }

TEST(GltfExport, HandBuiltBodyMatchesFkLinear) {
  const auto s = Body();
  mocap::GltfOptions opt;
  opt.units_to_metres = 0.01;
  const std::vector<mocap::GltfClip> clips = {{"walk", BodyMotion(s, 40, 1)},
                                              {"turn", BodyMotion(s, 7, 2)}};
  const auto model = LoadGlb(mocap::ExportGltfString(s, clips, opt, true));
  EXPECT_LT(CheckExport(model, s, clips, opt), kTol);
  // Two roots: one untransformed common root holds both, and is the skin's skeleton.
  ASSERT_EQ(model.scenes[0].nodes.size(), 2u);  // Armature + Body
  const auto& arm = model.nodes.at(model.scenes[0].nodes[0]);
  EXPECT_EQ(arm.name, "Armature");
  EXPECT_EQ(arm.children, (std::vector<int>{0, 10}));
  EXPECT_EQ(model.skins[0].skeleton, model.scenes[0].nodes[0]);
  // Translation samplers: the moving root and the stretching Spine only.
  std::vector<int> moved;
  for (const auto& ch : model.animations[0].channels)
    if (ch.target_path == "translation") moved.push_back(ch.target_node);
  EXPECT_EQ(moved, (std::vector<int>{0, 1}));
}

// A channel that holds one value throughout (as Bandai-Namco's position channels do, off the
// joint's offset) is two keys at the clip's ends, and the file plays the same motion: every
// frame's world transforms equal forward kinematics, in linear and in step interpolation. A
// root's channels keep a key a frame (the clip's clock).
TEST(GltfExport, AConstantChannelIsTwoKeysAndPlaysTheSame) {
  const auto s = Body();
  const int frames = 30;
  auto m = BodyMotion(s, frames, 6);
  const Quaterniond tilt(Eigen::AngleAxisd(0.4, Vector3d(1, 2, 0).normalized()));
  for (int f = 0; f < frames; ++f) {
    m.translation(f, 4) = s.offsets[4] + Vector3d(0.5, 1.5, -2);  // LeftLeg: off its offset
    m.rotation(f, 2) = tilt;                                      // Head: one tilt throughout
    m.rotation(f, 10) = tilt;  // Prop, a root: it keeps a key a frame, the clip's clock
  }
  for (auto interp : {mocap::GltfInterpolation::kLinear, mocap::GltfInterpolation::kStep}) {
    mocap::GltfOptions opt;
    opt.units_to_metres = 0.01;
    opt.interpolation = interp;
    const std::vector<mocap::GltfClip> clips = {{"hold", m}};
    const auto model = LoadGlb(mocap::ExportGltfString(s, clips, opt, true));
    EXPECT_LT(CheckExport(model, s, clips, opt), kTol);
    const auto& anim = model.animations.at(0);
    auto keys = [&](int node, const std::string& path) {
      for (const auto& ch : anim.channels)
        if (ch.target_node == node && ch.target_path == path)
          return static_cast<int>(model.accessors.at(anim.samplers.at(ch.sampler).input).count);
      return 0;
    };
    EXPECT_EQ(keys(4, "translation"), 2) << "LeftLeg's constant translation";
    EXPECT_EQ(keys(2, "rotation"), 2) << "Head's constant rotation";
    EXPECT_EQ(keys(0, "translation"), frames) << "the moving root";
    EXPECT_EQ(keys(10, "rotation"), frames) << "a root's constant rotation";
    EXPECT_EQ(keys(1, "rotation"), frames) << "Spine turns";
    EXPECT_EQ(keys(7, "translation"), 0) << "RightLeg stays at its offset: no channel";
    // The two keys sit at the first and the last frame's times.
    for (const auto& ch : anim.channels)
      if (ch.target_node == 4 && ch.target_path == "translation") {
        const auto& in = model.accessors.at(anim.samplers.at(ch.sampler).input);
        ASSERT_EQ(in.minValues.size(), 1u);
        EXPECT_DOUBLE_EQ(in.minValues[0], 0.0);
        EXPECT_FLOAT_EQ(static_cast<float>(in.maxValues[0]),
                        static_cast<float>((frames - 1) * m.frame_time));
      }
  }
}

TEST(GltfExport, StepInterpolationZUpAndSingleFrame) {
  const auto s = Body();
  mocap::GltfOptions opt;
  opt.units_to_metres = 0.01;
  opt.interpolation = mocap::GltfInterpolation::kStep;
  opt.orientation = mocap::GltfZUpToYUp();
  const std::vector<mocap::GltfClip> clips = {{"a", BodyMotion(s, 25, 3)},
                                              {"rest", BodyMotion(s, 1, 4)}};
  const auto model = LoadGlb(mocap::ExportGltfString(s, clips, opt, true));
  EXPECT_LT(CheckExport(model, s, clips, opt), kTol);
  // Z up to Y up: a point 1 unit up along source Z ends up along glTF +Y.
  EXPECT_TRUE((mocap::GltfZUpToYUp() * Vector3d::UnitZ()).isApprox(Vector3d::UnitY()));
}

TEST(GltfExport, WithoutMeshAndSingleJoint) {
  mocap::Skeleton s;
  s.Add("Only", -1, Vector3d(1, 2, 3));
  mocap::Motion m = mocap::Motion::Zero(5, 1, 0.1);
  for (int f = 0; f < 5; ++f) {
    m.translation(f, 0) = Vector3d(f, 0, 0);
    m.rotation(f, 0) = Quaterniond(Eigen::AngleAxisd(0.5 * f, Vector3d::UnitY()));
  }
  for (bool mesh : {false, true}) {
    mocap::GltfOptions opt;
    opt.mesh = mesh;
    const std::vector<mocap::GltfClip> clips = {{"", m}};
    const auto model = LoadGlb(mocap::ExportGltfString(s, clips, opt, true));
    EXPECT_LT(CheckExport(model, s, clips, opt), kTol);
    EXPECT_EQ(model.meshes.size(), mesh ? 1u : 0u);
    EXPECT_EQ(model.animations[0].name, "clip0");
  }
}

TEST(GltfExport, BodyMeshIsClosedOutwardAndNormalized) {
  const auto s = Body();
  const auto model =
      LoadGlb(mocap::ExportGltfString(s, {{"a", BodyMotion(s, 2, 5)}}, mocap::GltfOptions{}, true));
  const auto& prim = model.meshes.at(0).primitives.at(0);
  EXPECT_EQ(prim.mode, TINYGLTF_MODE_TRIANGLES);
  int n = 0;
  const auto p = ReadFloats(model, prim.attributes.at("POSITION"), &n);
  const auto nrm = ReadFloats(model, prim.attributes.at("NORMAL"), nullptr);
  const auto idx = ReadInts(model, prim.indices);
  const auto& pa = model.accessors[prim.attributes.at("POSITION")];
  // Declared bounds equal the data.
  for (int c = 0; c < 3; ++c) {
    float lo = p[c], hi = p[c];
    for (std::size_t v = 0; v < p.size() / 3; ++v) {
      lo = std::min(lo, p[3 * v + c]);
      hi = std::max(hi, p[3 * v + c]);
    }
    EXPECT_EQ(pa.minValues[c], lo);
    EXPECT_EQ(pa.maxValues[c], hi);
  }
  // 9 bones: 12 joints less the 2 roots (Hips, Prop), less Prop_end (a single-child root's).
  EXPECT_EQ(idx.size(), 9u * 36u);
  for (std::size_t t = 0; t < idx.size(); t += 3) {
    Vector3d v[3];
    for (int k = 0; k < 3; ++k)
      v[k] = Vector3d(p[3 * idx[t + k]], p[3 * idx[t + k] + 1], p[3 * idx[t + k] + 2]);
    const Vector3d face_n = (v[1] - v[0]).cross(v[2] - v[0]);
    const Vector3d stored(nrm[3 * idx[t]], nrm[3 * idx[t] + 1], nrm[3 * idx[t] + 2]);
    EXPECT_NEAR(stored.norm(), 1.0, 1e-6);
    EXPECT_GT(face_n.dot(stored), 0) << "triangle " << t / 3 << " winds against its normal";
  }
}

TEST(GltfExport, GltfPlusBinAndGlbFilesAtomically) {
  const std::string dir = mocap_test::TempDir("gltf-files");
  const auto s = Body();
  mocap::GltfOptions opt;
  opt.units_to_metres = 0.01;
  const std::vector<mocap::GltfClip> clips = {{"walk", BodyMotion(s, 12, 6)}};
  const std::string gltf = TempFile(dir, "my body.gltf"), glb = TempFile(dir, "b.GLB");
  mocap::ExportGltfFile(gltf, s, clips, opt);
  mocap::ExportGltf(glb, s, clips[0].motion, opt);
  EXPECT_TRUE(fs::exists(dir + "/my body.bin"));
  const std::string text = mocap::ReadFileToString(gltf);
  EXPECT_NE(text.find("\"uri\": \"my%20body.bin\""), std::string::npos);
  EXPECT_LT(CheckExport(LoadFile(gltf), s, clips, opt), kTol);
  EXPECT_EQ(mocap::ReadFileToString(glb).substr(0, 4), "glTF");
  auto one = clips;
  one[0].name = "clip";
  EXPECT_LT(CheckExport(LoadFile(glb), s, one, opt), kTol);
  // Self-contained .gltf from memory (data URI).
  const std::string embedded = mocap::ExportGltfString(s, clips, opt, false);
  EXPECT_NE(embedded.find("data:application/octet-stream;base64,"), std::string::npos);
  // Nothing but the outputs is left behind.
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++entries;
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
  }
  EXPECT_EQ(entries, 3);
  EXPECT_THROW(mocap::ExportGltfFile(dir + "/x.fbx", s, clips, opt), mocap::UsageError);
  EXPECT_THROW(mocap::ExportGltfFile(dir + "/no/such/dir/x.glb", s, clips, opt), mocap::IoError);
}

TEST(GltfExport, BadInputIsAClearError) {
  const auto s = Body();
  const mocap::GltfOptions opt;
  auto expect_message = [&](const std::vector<mocap::GltfClip>& clips, const std::string& what) {
    try {
      mocap::ExportGltfString(s, clips, opt, true);
      ADD_FAILURE() << "no error for " << what;
    } catch (const mocap::Error& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  expect_message({}, "no clips");
  expect_message({{"empty", mocap::Motion::Zero(0, s.num_joints(), 1.0 / 30)}},
                 "clip 'empty' has no frames");
  // No frames and a bad frame time are bad data (exit 1 in the CLI), not bad usage.
  try {
    mocap::ExportGltfString(s, {{"empty", mocap::Motion::Zero(0, s.num_joints(), 1.0)}}, opt, true);
    ADD_FAILURE() << "no error";
  } catch (const mocap::UsageError& e) {
    ADD_FAILURE() << "a usage error: " << e.what();
  } catch (const mocap::Error&) {
  }
  expect_message({{"few", mocap::Motion::Zero(3, 2, 1.0 / 30)}}, "has 2 joints");
  auto nan = BodyMotion(s, 5, 7);
  nan.translation(3, 2).y() = std::nan("");
  expect_message({{"nan", nan}}, "frame 4, joint 'Head'");
  auto inf = BodyMotion(s, 5, 7);
  inf.rotation(1, 0).w() = INFINITY;
  expect_message({{"inf", inf}}, "non-finite");
  auto zero_dt = BodyMotion(s, 5, 7);
  zero_dt.frame_time = 0;
  expect_message({{"dt", zero_dt}}, "frame time");
  mocap::GltfOptions bad;
  bad.units_to_metres = -1;
  EXPECT_THROW(mocap::ExportGltfString(s, {{"a", BodyMotion(s, 2, 1)}}, bad, true),
               mocap::UsageError);
}

// Values that fit a double but not a 32-bit float (a BVH OFFSET of 1e308 before the reader
// bounded them): the export stops, says what holds them, and writes nothing, instead of a file
// with infinite floats and null accessor bounds. In the skeleton (the node's rest translation)
// and in the motion only (an animation's output accessor).
TEST(GltfExport, ValuesAFloatCannotHoldAreRefusedAndNothingIsWritten) {
  for (const double huge : {1e41, 1e300}) {
    for (const bool in_skeleton : {true, false}) {
      SCOPED_TRACE(std::to_string(huge) + (in_skeleton ? " in the skeleton" : " in the motion"));
      mocap::Skeleton s = Body();
      const int end = s.Find("Head_end");
      if (in_skeleton) s.offsets[end] = Vector3d(0, huge, 0);
      mocap::Motion m = BodyMotion(s, 5, 3);
      for (int f = 0; f < m.num_frames; ++f) m.translation(f, end) = s.offsets[end];
      if (!in_skeleton) m.translation(3, end).y() = huge;
      const std::string where =
          in_skeleton ? "node 'Head_end' has a non-finite translation" : "accessor";
      mocap::GltfOptions opt;
      opt.units_to_metres = 0.01;
      for (const bool mesh : {true, false}) {
        opt.mesh = mesh;
        try {
          mocap::ExportGltfString(s, {{"walk", m}}, opt, true);
          ADD_FAILURE() << "no error (mesh " << mesh << ")";
        } catch (const mocap::UsageError& e) {
          ADD_FAILURE() << "a usage error for bad data: " << e.what();
        } catch (const mocap::Error& e) {
          EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos) << e.what();
          EXPECT_NE(std::string(e.what()).find(where), std::string::npos) << e.what();
          if (!in_skeleton) {
            EXPECT_NE(std::string(e.what()).find("node 'Head_end' translation"), std::string::npos)
                << e.what();
          }
        }
      }
      opt.mesh = true;
      const std::string dir = mocap_test::TempDir("gltf-huge");
      EXPECT_THROW(mocap::ExportGltfFile(dir + "/x.glb", s, {{"walk", m}}, opt), mocap::Error);
      EXPECT_THROW(mocap::ExportGltfFile(dir + "/x.gltf", s, {{"walk", m}}, opt), mocap::Error);
      EXPECT_TRUE(fs::is_empty(dir)) << "something was written";
    }
  }
}

// Every accessor of a normal export: finite data, and finite min / max of the right size on
// the POSITION attribute and every animation's key times, equal to the data's extremes.
TEST(GltfExport, AccessorBoundsArePresentAndFinite) {
  const auto s = Body();
  mocap::GltfOptions opt;
  opt.units_to_metres = 0.01;
  const auto model =
      LoadGlb(mocap::ExportGltfString(s, {{"walk", BodyMotion(s, 12, 4)}}, opt, true));
  std::vector<int> bounded = {model.meshes.at(0).primitives.at(0).attributes.at("POSITION")};
  for (const auto& sampler : model.animations.at(0).samplers) bounded.push_back(sampler.input);
  for (const int a : bounded) {
    SCOPED_TRACE(a);
    const auto& acc = model.accessors.at(a);
    int n = 0;
    const std::vector<float> data = ReadFloats(model, a, &n);
    ASSERT_EQ(acc.minValues.size(), static_cast<std::size_t>(n));
    ASSERT_EQ(acc.maxValues.size(), static_cast<std::size_t>(n));
    for (int c = 0; c < n; ++c) {
      float lo = INFINITY, hi = -INFINITY;
      for (std::size_t i = c; i < data.size(); i += n) {
        lo = std::min(lo, data[i]);
        hi = std::max(hi, data[i]);
      }
      EXPECT_TRUE(std::isfinite(acc.minValues[c]) && std::isfinite(acc.maxValues[c]));
      EXPECT_EQ(acc.minValues[c], lo);
      EXPECT_EQ(acc.maxValues[c], hi);
    }
  }
}

TEST(GltfExport, GuessUnits) {
  EXPECT_EQ(mocap::GuessUnitsToMetres(Body()), 0.01);  // 150 units from feet to head: cm
  mocap::Skeleton m;
  m.Add("Hips", -1, Vector3d(0, 0.9, 0));
  m.Add("Head", 0, Vector3d(0, 0.7, 0));
  EXPECT_EQ(mocap::GuessUnitsToMetres(m), 1.0);
  // Sizes no human unit explains keep the old rule.
  mocap::Skeleton chain;
  chain.Add("a", -1, Vector3d::Zero());
  chain.Add("b", 0, Vector3d(0, 6, 0));
  EXPECT_EQ(mocap::GuessUnitsToMetres(chain), 0.01);
  // The one unit table (by hand: CMU's unit is 1/0.45 inch).
  EXPECT_STREQ(mocap::GuessLengthUnit(1.7).name, "m");
  EXPECT_DOUBLE_EQ(mocap::GuessLengthUnit(28.6).to_metres, 0.0254 / 0.45);
  EXPECT_DOUBLE_EQ(mocap::GuessLengthUnit(66).to_metres, 0.0254);
  EXPECT_DOUBLE_EQ(mocap::GuessLengthUnit(170).to_metres, 0.01);
  EXPECT_DOUBLE_EQ(mocap::GuessLengthUnit(1700).to_metres, 0.001);
  EXPECT_STREQ(mocap::GuessLengthUnit(8).name, "unknown");
}

// Every human figure of the corpus exports at a human height (issue 15: CMU-family clips, in
// CMU's units, exported 0.26 m tall, PyMO's inches 0.58 m), and retargeting reports the same
// unit the export scales by.
TEST(GltfExport, CorpusFiguresExportAtHumanHeight) {
  const auto files = mocap_test::CorpusFiles();
  MOCAP_REQUIRE_DATA(files, "the BVH corpus");
  int checked = 0;
  for (const auto& f : files) {
    if (f.find("sinusoidal") != std::string::npos) continue;  // a test chain, not a body
    SCOPED_TRACE(f);
    mocap::Skeleton s;
    mocap::Motion m;
    mocap::ToSkeletonMotion(mocap::ReadBvhFile(f), &s, &m);
    if (m.num_frames == 0) continue;
    const double height = mocap::FigureHeight(s, m);
    const double metres = mocap::GuessUnitsToMetres(s) * height;
    EXPECT_GT(metres, 1.2) << height;
    EXPECT_LT(metres, 2.0) << height;
    mocap::RetargetReport r;
    try {
      mocap::Retarget(s, m, {}, &r);
    } catch (const mocap::Error&) {
      continue;  // not every corpus file is a body the retargeter maps
    }
    EXPECT_EQ(r.source_units, mocap::GuessLengthUnit(r.source_height).name);
    EXPECT_DOUBLE_EQ(mocap::GuessLengthUnit(r.source_height).to_metres,
                     mocap::GuessUnitsToMetres(s))
        << r.source_units;
    ++checked;
  }
  EXPECT_GE(checked, 20);
}

// ---- real files --------------------------------------------------------------------------

double ExportAndCheckBvh(const std::string& path, mocap::GltfInterpolation interp) {
  mocap::Skeleton s;
  mocap::GltfClip clip;
  clip.name = fs::path(path).stem().string();
  mocap::ToSkeletonMotion(mocap::ReadBvhFile(path), &s, &clip.motion);
  mocap::GltfOptions opt;
  opt.units_to_metres = mocap::GuessUnitsToMetres(s);
  opt.interpolation = interp;
  const std::vector<mocap::GltfClip> clips = {clip};
  return CheckExport(LoadGlb(mocap::ExportGltfString(s, clips, opt, true)), s, clips, opt);
}

TEST(GltfExport, CorpusFilesMatchFk) {
  const auto files = mocap_test::CorpusFiles();
  MOCAP_REQUIRE_DATA(files, "the BVH corpus");
  std::size_t i = 0;
  for (const auto& f : files) {
    SCOPED_TRACE(f);
    const auto interp =
        i++ % 5 == 4 ? mocap::GltfInterpolation::kStep : mocap::GltfInterpolation::kLinear;
    EXPECT_LT(ExportAndCheckBvh(f, interp), kTol);
  }
}

TEST(GltfExport, BandaiClipsMatchFk) {
  const auto files = mocap_test::BandaiFiles();
  MOCAP_REQUIRE_DATA(files, "the Bandai-Namco clips");
  for (std::size_t i = 0; i < files.size(); i += files.size() / 6 + 1) {
    SCOPED_TRACE(files[i]);
    EXPECT_LT(ExportAndCheckBvh(files[i], mocap::GltfInterpolation::kLinear), kTol);
  }
}

// Several clips of one skeleton in one file: each animation plays its own clip.
TEST(GltfExport, BandaiSeveralClipsInOneFile) {
  const auto files = mocap_test::BandaiFiles();
  MOCAP_REQUIRE_DATA(files, "the Bandai-Namco clips");
  mocap::Skeleton s;
  std::vector<mocap::GltfClip> clips;
  for (std::size_t i = 0; i < 3 && i * 500 < files.size(); ++i) {
    mocap::GltfClip clip;
    clip.name = fs::path(files[i * 500]).stem().string();
    mocap::ToSkeletonMotion(mocap::ReadBvhFile(files[i * 500]), &s, &clip.motion);
    clips.push_back(std::move(clip));
  }
  mocap::GltfOptions opt;
  opt.units_to_metres = 0.01;
  EXPECT_LT(CheckExport(LoadGlb(mocap::ExportGltfString(s, clips, opt, true)), s, clips, opt),
            kTol);
}

}  // namespace

namespace {

// The two chunks of a GLB: its JSON, parsed, and its BIN bytes; the header checked on the way.
std::pair<nlohmann::json, std::string> GlbChunks(const std::string& glb) {
  EXPECT_GE(glb.size(), 20u);
  std::uint32_t head[5];
  std::memcpy(head, glb.data(), sizeof head);
  EXPECT_EQ(head[0], 0x46546C67u);  // "glTF"
  EXPECT_EQ(head[1], 2u);
  EXPECT_EQ(head[2], glb.size());
  EXPECT_EQ(head[3] % 4, 0u);
  EXPECT_EQ(head[4], 0x4E4F534Au);  // JSON
  const std::size_t bin_at = 20 + head[3];
  std::string bin;
  if (glb.size() > bin_at) {
    std::uint32_t chunk[2];
    std::memcpy(chunk, glb.data() + bin_at, sizeof chunk);
    EXPECT_EQ(chunk[1], 0x004E4942u);  // BIN
    EXPECT_EQ(bin_at + 8 + chunk[0], glb.size());
    bin = glb.substr(bin_at + 8);
  }
  return {nlohmann::json::parse(glb.substr(20, head[3])), bin};
}

// What tinygltf's own writer makes of the model it reads from `glb`.
std::string TinygltfRewrite(const std::string& glb) {
  tinygltf::Model model = LoadGlb(glb);
  std::ostringstream out(std::ios::binary);
  tinygltf::TinyGLTF writer;
  EXPECT_TRUE(writer.WriteGltfSceneToStream(&model, out, false, true));
  return std::move(out).str();
}

}  // namespace

// The exporter writes its GLB itself, not through tinygltf's writer. Read back by tinygltf and
// written again by tinygltf's writer, every file gives the same JSON (as parsed values) and the
// same BIN bytes: nothing is lost, mistyped or misplaced, on real files of every corpus family,
// several clips, no mesh, STEP keys, Z up, and names that JSON must escape.
TEST(GltfExport, TheWrittenGlbIsWhatTinygltfWritesOfTheSameModel) {
  std::vector<std::pair<std::string, std::string>> cases;  // what, GLB bytes
  {
    auto s = Body();
    s.names[1] = "quote \" backslash \\ tab \t bell \x07 \xc3\xa9";
    mocap::GltfOptions opt;
    opt.interpolation = mocap::GltfInterpolation::kStep;
    opt.orientation = mocap::GltfZUpToYUp();
    cases.emplace_back(
        "odd names, STEP, Z up",
        mocap::ExportGltfString(
            s, {{"a \"b\"", BodyMotion(s, 25, 3)}, {"rest", BodyMotion(s, 1, 4)}}, opt, true));
    opt.mesh = false;
    cases.emplace_back("no mesh",
                       mocap::ExportGltfString(s, {{"", BodyMotion(s, 7, 5)}}, opt, true));
  }
  const auto files = mocap_test::CorpusFiles();
  for (std::size_t i = 0; i < files.size(); i += 3) {
    mocap::Skeleton s;
    mocap::Motion m;
    mocap::ToSkeletonMotion(mocap::ReadBvhFile(files[i]), &s, &m);
    mocap::GltfOptions opt;
    opt.units_to_metres = mocap::GuessUnitsToMetres(s);
    cases.emplace_back(files[i], mocap::ExportGltfString(s, {{"clip", m}}, opt, true));
  }
  for (const auto& [what, glb] : cases) {
    SCOPED_TRACE(what);
    const auto ours = GlbChunks(glb);
    const auto theirs = GlbChunks(TinygltfRewrite(glb));
    EXPECT_EQ(ours.first, theirs.first);
    EXPECT_TRUE(ours.second == theirs.second) << "BIN chunks differ";
  }
  if (files.empty()) GTEST_SKIP() << "the BVH corpus is absent: only the hand-made cases ran";
}
