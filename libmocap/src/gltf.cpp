// glTF 2.0 export: builds a tinygltf::Model (nodes, skin, body mesh, animations), checks it,
// and writes its JSON and GLB directly (tinygltf only for a .gltf with the buffer embedded). The
// tinygltf library comes from Debian's libtinygltf-dev as a shared library (its implementation and
// the stb image code it needs live there), so no TINYGLTF_IMPLEMENTATION here and no stb
// definitions that could meet another file's.
#include "mocap/gltf.h"
#include "mocap/ops.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "detail/glb.h"
#include "detail/gltf_mesh.h"
#include "mocap/error.h"
#include "mocap/io.h"

namespace mocap {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

// Appends typed data to the single buffer, one bufferView per accessor (4-byte aligned), and
// records the accessor. Keeping a view per accessor means no byteStride is ever needed.
class BufferBuilder {
 public:
  explicit BufferBuilder(tinygltf::Model* model) : model_(model) { model_->buffers.emplace_back(); }

  int Add(const void* data, std::size_t bytes, int component_type, int type, std::size_t count,
          int target, std::vector<double> min = {}, std::vector<double> max = {}) {
    auto& buf = model_->buffers[0].data;
    const std::size_t offset = buf.size();
    buf.resize(offset + ((bytes + 3) & ~std::size_t{3}), 0);
    if (bytes > 0) std::memcpy(buf.data() + offset, data, bytes);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = offset;
    view.byteLength = bytes;
    view.target = target;
    model_->bufferViews.push_back(std::move(view));
    tinygltf::Accessor acc;
    acc.bufferView = static_cast<int>(model_->bufferViews.size()) - 1;
    acc.componentType = component_type;
    acc.type = type;
    acc.count = count;
    acc.minValues = std::move(min);
    acc.maxValues = std::move(max);
    model_->accessors.push_back(std::move(acc));
    return static_cast<int>(model_->accessors.size()) - 1;
  }

  void Reserve(std::size_t bytes) { model_->buffers[0].data.reserve(bytes); }

 private:
  tinygltf::Model* model_;
};

// Whether `count` vectors of N floats are all the first one, float for float.
template <int N>
bool Constant(const float* v, std::size_t count) {
  for (std::size_t i = 1; i < count; ++i)
    for (int c = 0; c < N; ++c)
      if (v[i * N + c] != v[c]) return false;
  return true;
}

// Per-component min and max of float vectors (as the floats themselves, so the declared
// bounds equal the stored data exactly, which the validator checks).
template <int N>
void MinMax(const float* v, std::size_t count, std::vector<double>* mn, std::vector<double>* mx) {
  mn->assign(N, std::numeric_limits<double>::infinity());
  mx->assign(N, -std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < count; ++i)
    for (int c = 0; c < N; ++c) {
      const double x = v[i * N + c];
      (*mn)[c] = std::min((*mn)[c], x);
      (*mx)[c] = std::max((*mx)[c], x);
    }
}

std::string ClipName(const GltfClip& clip, std::size_t i) {
  return clip.name.empty() ? "clip" + std::to_string(i) : clip.name;
}

void CheckInput(const Skeleton& skeleton, const std::vector<GltfClip>& clips,
                const GltfOptions& options) {
  skeleton.Validate();
  if (skeleton.num_joints() == 0) throw UsageError("glTF export: the skeleton has no joints");
  if (skeleton.num_joints() > 65535)
    throw UsageError("glTF export: more than 65,535 joints do not fit JOINTS_0");
  if (clips.empty()) throw UsageError("glTF export: no clips given");
  if (!(options.units_to_metres > 0) || !std::isfinite(options.units_to_metres))
    throw UsageError("glTF export: units_to_metres must be positive and finite");
  if (!options.orientation.coeffs().allFinite() ||
      std::abs(options.orientation.norm() - 1.0) > 1e-6)
    throw UsageError("glTF export: orientation must be a unit quaternion");
  if (!(options.bone_width_ratio > 0) || !(options.max_bone_width_m > 0) ||
      !std::isfinite(options.bone_width_ratio) || !std::isfinite(options.max_bone_width_m))
    throw UsageError("glTF export: bone widths must be positive");
  for (std::size_t i = 0; i < clips.size(); ++i) {
    const Motion& m = clips[i].motion;
    const std::string name = "glTF export: clip '" + ClipName(clips[i], i) + "'";
    if (m.num_frames <= 0) throw Error(name + " has no frames");
    if (m.num_joints != skeleton.num_joints())
      throw UsageError(name + " has " + std::to_string(m.num_joints) + " joints, the skeleton " +
                       std::to_string(skeleton.num_joints()));
    const std::size_t n = m.Index(m.num_frames, 0);
    if (m.rotations.size() != n || m.translations.size() != n)
      throw UsageError(name + ": motion arrays do not match its frame and joint counts");
    if (!(m.frame_time > 0) || !std::isfinite(m.frame_time))
      throw Error(name + ": frame time must be positive and finite");
    if (!(m.frame_time * (m.num_frames - 1) < 1e7))
      throw UsageError(name + ": clip longer than float key times can hold");
    for (std::size_t k = 0; k < n; ++k) {
      if (!m.rotations[k].coeffs().allFinite() || !m.translations[k].allFinite() ||
          m.rotations[k].squaredNorm() < 1e-12)
        throw Error(name + " has a non-finite or zero value at frame " +
                    std::to_string(k / m.num_joints + 1) + ", joint '" +
                    skeleton.names[k % m.num_joints] + "'");
    }
  }
}

std::vector<double> Vec(const Vector3d& v) { return {v.x(), v.y(), v.z()}; }
std::vector<double> Vec(const Quaterniond& q) { return {q.x(), q.y(), q.z(), q.w()}; }

// Column-major inverse of the rest world transform (rotation C, position p), built from the
// transposed rotation so the last row is exactly (0, 0, 0, 1).
void InverseBind(const Quaterniond& c, const Vector3d& p, float* out16) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();  // column-major, as glTF stores it
  const Eigen::Matrix3d rt = c.normalized().toRotationMatrix().transpose();
  m.topLeftCorner<3, 3>() = rt;
  m.topRightCorner<3, 1>() = -(rt * p);
  for (int i = 0; i < 16; ++i) out16[i] = static_cast<float>(m.data()[i]);
}

void AddAnimation(const Skeleton& skeleton, const GltfClip& clip, std::size_t clip_index,
                  const GltfOptions& options, const std::vector<Vector3d>& rest_local,
                  BufferBuilder* bufs, tinygltf::Model* model) {
  const Motion& m = clip.motion;
  const int nj = skeleton.num_joints();
  const std::size_t nf = static_cast<std::size_t>(m.num_frames);
  const double s = options.units_to_metres;
  const Quaterniond& c = options.orientation;
  const std::string interp = options.interpolation == GltfInterpolation::kStep ? "STEP" : "LINEAR";

  tinygltf::Animation anim;
  anim.name = ClipName(clip, clip_index);

  std::vector<float> times(nf);
  for (std::size_t f = 0; f < nf; ++f) times[f] = static_cast<float>(f * m.frame_time);
  for (std::size_t f = 1; f < nf; ++f)
    if (!(times[f] > times[f - 1]))
      throw UsageError("glTF export: clip '" + anim.name +
                       "': frame time too small for distinct float key times");
  const int input = bufs->Add(times.data(), nf * sizeof(float), TINYGLTF_COMPONENT_TYPE_FLOAT,
                              TINYGLTF_TYPE_SCALAR, nf, 0, {times.front()}, {times.back()});

  // A channel that holds one value on every frame gets two keys, at the first and the last
  // frame's time, instead of one per frame: the same motion in any viewer, in a fraction of the
  // bytes (Bandai-Namco's clips carry a constant position channel on every joint, 28% of each
  // file). Its key times are one shared accessor, made when first needed. A root's channels
  // keep a key a frame: they are the clip's clock, so that a reader of a clip that stands still
  // still finds its frames and frame rate.
  int input_ends = -1;
  auto ends = [&] {
    if (input_ends < 0) {
      const float t[2] = {times.front(), times.back()};
      input_ends = bufs->Add(t, sizeof t, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, 2, 0,
                             {t[0]}, {t[1]});
    }
    return input_ends;
  };
  auto add_channel = [&](int output, int node, const char* path, bool constant = false) {
    tinygltf::AnimationSampler sampler;
    sampler.input = constant ? ends() : input;
    sampler.output = output;
    sampler.interpolation = interp;
    anim.samplers.push_back(std::move(sampler));
    tinygltf::AnimationChannel channel;
    channel.sampler = static_cast<int>(anim.samplers.size()) - 1;
    channel.target_node = node;
    channel.target_path = path;
    anim.channels.push_back(std::move(channel));
  };

  std::vector<float> rot(nf * 4), tr(nf * 3);
  for (int j = 0; j < nj; ++j) {
    const bool root = skeleton.parents[j] < 0;
    // Rotations: normalized, sign flipped where needed so consecutive keys have a
    // non-negative dot product (slerp then takes the short way, no spinning between keys).
    Quaterniond prev = root ? c : Quaterniond::Identity();
    bool constant_rest = true;
    for (std::size_t f = 0; f < nf; ++f) {
      Quaterniond q = m.rotation(static_cast<int>(f), j).normalized();
      if (root) q = c * q;
      if (q.coeffs().dot(prev.coeffs()) < 0) q.coeffs() = -q.coeffs();
      prev = q;
      float* o = &rot[f * 4];
      o[0] = static_cast<float>(q.x());
      o[1] = static_cast<float>(q.y());
      o[2] = static_cast<float>(q.z());
      o[3] = static_cast<float>(q.w());
      if (!root && (o[0] != 0 || o[1] != 0 || o[2] != 0)) constant_rest = false;
    }
    // End Sites carry no rotation channels; skip them when they stay at identity.
    if (!(skeleton.is_end_site[j] && constant_rest)) {
      if (!root && nf > 2 && Constant<4>(rot.data(), nf)) {
        std::copy(rot.begin(), rot.begin() + 4, rot.begin() + 4);
        add_channel(bufs->Add(rot.data(), 8 * sizeof(float), TINYGLTF_COMPONENT_TYPE_FLOAT,
                              TINYGLTF_TYPE_VEC4, 2, 0),
                    j, "rotation", true);
      } else {
        const int out = bufs->Add(rot.data(), rot.size() * sizeof(float),
                                  TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, nf, 0);
        add_channel(out, j, "rotation");
      }
    }
    // Translations: a sampler only where they differ (as stored floats) from the node's rest.
    const Eigen::Vector3f rest = rest_local[j].cast<float>();
    bool moves = false;
    for (std::size_t f = 0; f < nf; ++f) {
      Vector3d t = s * m.translation(static_cast<int>(f), j);
      if (root) t = c * t;
      float* o = &tr[f * 3];
      for (int k = 0; k < 3; ++k) {
        o[k] = static_cast<float>(t[k]);
        if (o[k] != rest[k]) moves = true;
      }
    }
    if (moves && !root && nf > 2 && Constant<3>(tr.data(), nf)) {
      std::copy(tr.begin(), tr.begin() + 3, tr.begin() + 3);
      add_channel(bufs->Add(tr.data(), 6 * sizeof(float), TINYGLTF_COMPONENT_TYPE_FLOAT,
                            TINYGLTF_TYPE_VEC3, 2, 0),
                  j, "translation", true);
    } else if (moves) {
      const int out = bufs->Add(tr.data(), tr.size() * sizeof(float), TINYGLTF_COMPONENT_TYPE_FLOAT,
                                TINYGLTF_TYPE_VEC3, nf, 0);
      add_channel(out, j, "translation");
    }
  }
  model->animations.push_back(std::move(anim));
}

void AddMesh(const Skeleton& skeleton, const GltfOptions& options,
             const std::vector<Vector3d>& rest_world, BufferBuilder* bufs, tinygltf::Model* model,
             tinygltf::Scene* scene) {
  const detail::BodyMesh body = detail::MakeBodyMesh(skeleton, rest_world, options.bone_width_ratio,
                                                     options.max_bone_width_m);
  const std::size_t nv = body.positions.size() / 3;

  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  std::vector<double> mn, mx;
  MinMax<3>(body.positions.data(), nv, &mn, &mx);
  prim.attributes["POSITION"] = bufs->Add(
      body.positions.data(), body.positions.size() * sizeof(float), TINYGLTF_COMPONENT_TYPE_FLOAT,
      TINYGLTF_TYPE_VEC3, nv, TINYGLTF_TARGET_ARRAY_BUFFER, mn, mx);
  prim.attributes["NORMAL"] = bufs->Add(body.normals.data(), body.normals.size() * sizeof(float),
                                        TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, nv,
                                        TINYGLTF_TARGET_ARRAY_BUFFER);
  if (skeleton.num_joints() <= 256) {
    std::vector<std::uint8_t> joints(nv * 4, 0);
    for (std::size_t v = 0; v < nv; ++v) joints[v * 4] = static_cast<std::uint8_t>(body.joint[v]);
    prim.attributes["JOINTS_0"] =
        bufs->Add(joints.data(), joints.size(), TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                  TINYGLTF_TYPE_VEC4, nv, TINYGLTF_TARGET_ARRAY_BUFFER);
  } else {
    std::vector<std::uint16_t> joints(nv * 4, 0);
    for (std::size_t v = 0; v < nv; ++v) joints[v * 4] = static_cast<std::uint16_t>(body.joint[v]);
    prim.attributes["JOINTS_0"] =
        bufs->Add(joints.data(), joints.size() * 2, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                  TINYGLTF_TYPE_VEC4, nv, TINYGLTF_TARGET_ARRAY_BUFFER);
  }
  std::vector<float> weights(nv * 4, 0.0f);
  for (std::size_t v = 0; v < nv; ++v) weights[v * 4] = 1.0f;
  prim.attributes["WEIGHTS_0"] =
      bufs->Add(weights.data(), weights.size() * sizeof(float), TINYGLTF_COMPONENT_TYPE_FLOAT,
                TINYGLTF_TYPE_VEC4, nv, TINYGLTF_TARGET_ARRAY_BUFFER);
  if (nv <= 65535) {
    std::vector<std::uint16_t> idx(body.indices.begin(), body.indices.end());
    prim.indices =
        bufs->Add(idx.data(), idx.size() * 2, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                  TINYGLTF_TYPE_SCALAR, idx.size(), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  } else {
    prim.indices = bufs->Add(body.indices.data(), body.indices.size() * 4,
                             TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR,
                             body.indices.size(), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  }

  tinygltf::Material mat;
  mat.name = "Body";
  mat.pbrMetallicRoughness.baseColorFactor = {0.8, 0.55, 0.3, 1.0};
  mat.pbrMetallicRoughness.metallicFactor = 0.0;
  mat.pbrMetallicRoughness.roughnessFactor = 0.7;
  model->materials.push_back(std::move(mat));
  prim.material = 0;

  tinygltf::Mesh mesh;
  mesh.name = "Body";
  mesh.primitives.push_back(std::move(prim));
  model->meshes.push_back(std::move(mesh));

  // A skinned mesh node sits at the scene root without a transform (the skin places it).
  tinygltf::Node node;
  node.name = "Body";
  node.mesh = 0;
  node.skin = 0;
  model->nodes.push_back(std::move(node));
  scene->nodes.push_back(static_cast<int>(model->nodes.size()) - 1);
}

tinygltf::Model BuildModel(const Skeleton& skeleton, const std::vector<GltfClip>& clips,
                           const GltfOptions& options) {
  CheckInput(skeleton, clips, options);
  const int nj = skeleton.num_joints();
  const double s = options.units_to_metres;
  const Quaterniond& c = options.orientation;

  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = options.generator;
  BufferBuilder bufs(&model);
  std::size_t frames = 0;
  for (const auto& clip : clips) frames += static_cast<std::size_t>(clip.motion.num_frames);
  bufs.Reserve(frames * static_cast<std::size_t>(nj) * 20 + 4096 +
               static_cast<std::size_t>(nj) * (64 + 24 * 44 + 72));

  // Rest pose in glTF space: local translation s * offset (rotated by C at the roots), local
  // rotation identity (C at the roots); every joint's rest world rotation is then C.
  std::vector<Vector3d> rest_local(nj), rest_world(nj);
  std::vector<int> roots;
  for (int j = 0; j < nj; ++j) {
    const int p = skeleton.parents[j];
    rest_local[j] = p < 0 ? Vector3d(c * (s * skeleton.offsets[j])) : s * skeleton.offsets[j];
    rest_world[j] = p < 0 ? rest_local[j] : Vector3d(rest_world[p] + c * rest_local[j]);
    if (p < 0) roots.push_back(j);
  }

  model.nodes.resize(nj);
  for (int j = 0; j < nj; ++j) {
    tinygltf::Node& node = model.nodes[j];
    node.name = skeleton.names[j];
    node.translation = Vec(rest_local[j]);
    if (skeleton.parents[j] < 0) {
      if (!c.isApprox(Quaterniond::Identity(), 0)) node.rotation = Vec(c);
    } else {
      model.nodes[skeleton.parents[j]].children.push_back(j);
    }
  }

  tinygltf::Scene scene;
  scene.name = "Scene";
  int skeleton_root = roots.front();
  if (roots.size() > 1) {
    tinygltf::Node armature;
    armature.name = "Armature";
    armature.children = roots;
    model.nodes.push_back(std::move(armature));
    skeleton_root = static_cast<int>(model.nodes.size()) - 1;
  }
  scene.nodes.push_back(skeleton_root);

  // The skin: every joint, inverse bind matrices of the rest pose.
  tinygltf::Skin skin;
  skin.name = "Skeleton";
  skin.skeleton = skeleton_root;
  skin.joints.resize(nj);
  std::vector<float> ibm(static_cast<std::size_t>(nj) * 16);
  for (int j = 0; j < nj; ++j) {
    skin.joints[j] = j;
    InverseBind(c, rest_world[j], &ibm[static_cast<std::size_t>(j) * 16]);
  }
  if (options.mesh) {
    skin.inverseBindMatrices =
        bufs.Add(ibm.data(), ibm.size() * sizeof(float), TINYGLTF_COMPONENT_TYPE_FLOAT,
                 TINYGLTF_TYPE_MAT4, static_cast<std::size_t>(nj), 0);
    model.skins.push_back(std::move(skin));
    AddMesh(skeleton, options, rest_world, &bufs, &model, &scene);
  }

  for (std::size_t i = 0; i < clips.size(); ++i)
    AddAnimation(skeleton, clips[i], i, options, rest_local, &bufs, &model);

  // GLB chunk lengths and glTF byte lengths are 32-bit.
  if (model.buffers[0].data.size() > 0xFFFF0000u)
    throw UsageError("glTF export: the clips need more than 4 GB, the most one buffer holds");
  model.scenes.push_back(std::move(scene));
  model.defaultScene = 0;
  model.buffers[0].name = "data";
  return model;
}

// What an accessor holds, for messages ("mesh 'Body' POSITION", "animation 'walk' input").
std::vector<std::string> AccessorRoles(const tinygltf::Model& model) {
  std::vector<std::string> roles(model.accessors.size());
  auto set = [&](int a, const std::string& role) {
    if (a >= 0 && static_cast<std::size_t>(a) < roles.size() && roles[a].empty()) roles[a] = role;
  };
  for (const auto& mesh : model.meshes)
    for (const auto& prim : mesh.primitives) {
      for (const auto& [name, a] : prim.attributes) set(a, "mesh '" + mesh.name + "' " + name);
      set(prim.indices, "mesh '" + mesh.name + "' indices");
    }
  for (const auto& skin : model.skins)
    set(skin.inverseBindMatrices, "skin '" + skin.name + "' inverse bind matrices");
  for (const auto& anim : model.animations) {
    for (const auto& ch : anim.channels) {
      if (ch.sampler < 0 || static_cast<std::size_t>(ch.sampler) >= anim.samplers.size()) continue;
      const auto& sampler = anim.samplers[ch.sampler];
      const std::string node =
          ch.target_node >= 0 && static_cast<std::size_t>(ch.target_node) < model.nodes.size()
              ? model.nodes[ch.target_node].name
              : std::to_string(ch.target_node);
      set(sampler.input, "animation '" + anim.name + "' key times");
      set(sampler.output, "animation '" + anim.name + "' node '" + node + "' " + ch.target_path);
    }
  }
  return roles;
}

// Checks what glTF 2.0 requires of the model before a byte of it is written, so that no
// invalid file is ever written: every node transform finite; every accessor with a count of at
// least 1, inside its buffer view, with finite float data and finite min / max of the right
// size that bound the data; min / max present on POSITION attributes and animation inputs,
// where the specification requires them. Throws mocap::Error naming the accessor.
void ValidateModel(const tinygltf::Model& model) {
  // Node transforms are read as 32-bit floats by viewers: finite, and within a float's range.
  const double float_max = std::numeric_limits<float>::max();
  for (const auto& node : model.nodes) {
    for (const double x : node.translation)
      if (!(std::abs(x) <= float_max))
        throw Error("glTF export: node '" + node.name +
                    "' has a non-finite translation (beyond the range of a 32-bit float)");
    for (const double x : node.rotation)
      if (!std::isfinite(x))
        throw Error("glTF export: node '" + node.name + "' has a non-finite rotation");
  }
  const std::vector<std::string> roles = AccessorRoles(model);
  std::vector<bool> needs_bounds(model.accessors.size(), false);
  for (const auto& mesh : model.meshes)
    for (const auto& prim : mesh.primitives) {
      const auto it = prim.attributes.find("POSITION");
      if (it != prim.attributes.end() && it->second >= 0 &&
          static_cast<std::size_t>(it->second) < needs_bounds.size())
        needs_bounds[it->second] = true;
    }
  for (const auto& anim : model.animations)
    for (const auto& sampler : anim.samplers)
      if (sampler.input >= 0 && static_cast<std::size_t>(sampler.input) < needs_bounds.size())
        needs_bounds[sampler.input] = true;

  for (std::size_t i = 0; i < model.accessors.size(); ++i) {
    const tinygltf::Accessor& a = model.accessors[i];
    const std::string name = "glTF export: accessor " + std::to_string(i) +
                             (roles[i].empty() ? std::string() : " (" + roles[i] + ")");
    if (a.count < 1) throw Error(name + " is empty; glTF needs at least one element");
    const int comps = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type));
    const int size = tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(a.componentType));
    if (comps <= 0 || size <= 0) throw Error(name + " has an unknown type");
    if (a.bufferView < 0 || static_cast<std::size_t>(a.bufferView) >= model.bufferViews.size())
      throw Error(name + " has no buffer view");
    const tinygltf::BufferView& view = model.bufferViews[a.bufferView];
    if (view.buffer < 0 || static_cast<std::size_t>(view.buffer) >= model.buffers.size())
      throw Error(name + ": its buffer view has no buffer");
    const auto& data = model.buffers[view.buffer].data;
    const std::size_t bytes = a.count * static_cast<std::size_t>(comps) * size;
    if (view.byteStride != 0 || a.byteOffset + bytes > view.byteLength ||
        view.byteOffset + view.byteLength > data.size())
      throw Error(name + " does not fit its buffer view");
    const std::size_t n = a.count * static_cast<std::size_t>(comps);
    std::vector<double> lo(comps, std::numeric_limits<double>::infinity()), hi(comps, -lo[0]);
    if (a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT) {
      const unsigned char* base = data.data() + view.byteOffset + a.byteOffset;
      // Finite unless every exponent bit is set; one pass without branches, then a second to
      // name the first bad element, only when there is one.
      std::uint32_t nonfinite = 0;
      for (std::size_t k = 0; k < n; ++k) {
        std::uint32_t u;
        std::memcpy(&u, base + k * sizeof(float), sizeof u);
        nonfinite |= static_cast<std::uint32_t>((u & 0x7F800000u) == 0x7F800000u);
      }
      if (nonfinite) {
        for (std::size_t k = 0; k < n; ++k) {
          float x;
          std::memcpy(&x, base + k * sizeof(float), sizeof(float));
          if (!std::isfinite(x))
            throw Error(name + " holds a non-finite value (element " + std::to_string(k / comps) +
                        ", component " + std::to_string(k % comps) +
                        "): a value of the source beyond the range of a 32-bit float?");
        }
      }
      if (!a.minValues.empty() || !a.maxValues.empty())
        for (std::size_t e = 0; e < a.count; ++e)
          for (int c = 0; c < comps; ++c) {
            float x;
            std::memcpy(&x, base + (e * comps + c) * sizeof(float), sizeof(float));
            lo[c] = std::min(lo[c], static_cast<double>(x));
            hi[c] = std::max(hi[c], static_cast<double>(x));
          }
    }
    const bool has_bounds = !a.minValues.empty() || !a.maxValues.empty();
    if (needs_bounds[i] && !has_bounds) throw Error(name + " lacks the min and max glTF requires");
    if (!has_bounds) continue;
    if (a.minValues.size() != static_cast<std::size_t>(comps) ||
        a.maxValues.size() != static_cast<std::size_t>(comps))
      throw Error(name + ": min and max need " + std::to_string(comps) + " values each");
    for (int c = 0; c < comps; ++c) {
      if (!std::isfinite(a.minValues[c]) || !std::isfinite(a.maxValues[c]))
        throw Error(name + " has a non-finite min or max");
      if (a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT &&
          (a.minValues[c] != lo[c] || a.maxValues[c] != hi[c]))
        throw Error(name + ": its min and max are not those of its data");
    }
  }
}

// The glTF JSON of the model BuildModel makes, written directly: compact, keys in the order
// tinygltf's writer gives them (sorted), each value as it holds it. Only the fields BuildModel
// fills are written; the tests read the output back with tinygltf's loader and compare it with
// what tinygltf writes of the same model. tinygltf's own writer builds a JSON tree of the whole
// file and copies the buffer three times: for the 2,902 Bandai clips in one `mocap convert`
// that was a fifth of the run (docs/bench-bvh.md, "Batch").
class JsonWriter {
 public:
  explicit JsonWriter(std::string* out) : out_(out) {}
  void Raw(const char* s) { out_->append(s); }
  void Char(char c) { out_->push_back(c); }
  void Key(const char* k) {
    Comma();
    Char('"');
    Raw(k);
    Raw("\":");
    first_ = true;  // the value follows without a comma
  }
  void Open(char c) {
    Comma();
    Char(c);
    first_ = true;
  }
  void Close(char c) {
    Char(c);
    first_ = false;
  }
  void Int(long long v) {
    Comma();
    char b[24];
    const auto r = std::to_chars(b, b + sizeof b, v);
    out_->append(b, r.ptr);
    first_ = false;
  }
  // The shortest text that reads back as v, with ".0" on integral values, as nlohmann writes.
  void Number(double v) {
    Comma();
    char b[40];
    const auto r = std::to_chars(b, b + sizeof b, v);
    out_->append(b, r.ptr);
    if (std::none_of(b, r.ptr, [](char c) { return c == '.' || c == 'e' || c == 'n' || c == 'i'; }))
      out_->append(".0");
    first_ = false;
  }
  void String(const std::string& v) {
    Comma();
    Char('"');
    static const char* hex = "0123456789abcdef";
    for (const unsigned char c : v) {
      switch (c) {
        case '"':
          Raw("\\\"");
          break;
        case '\\':
          Raw("\\\\");
          break;
        case '\b':
          Raw("\\b");
          break;
        case '\f':
          Raw("\\f");
          break;
        case '\n':
          Raw("\\n");
          break;
        case '\r':
          Raw("\\r");
          break;
        case '\t':
          Raw("\\t");
          break;
        default:
          if (c < 0x20) {
            Raw("\\u00");
            Char(hex[c >> 4]);
            Char(hex[c & 15]);
          } else {
            Char(static_cast<char>(c));
          }
      }
    }
    Char('"');
    first_ = false;
  }
  template <typename T>
  void Ints(const std::vector<T>& v) {
    Open('[');
    for (const auto x : v) Int(static_cast<long long>(x));
    Close(']');
  }
  void Numbers(const std::vector<double>& v) {
    Open('[');
    for (const double x : v) Number(x);
    Close(']');
  }
  // A member: its key, then its value.
  void Int(const char* k, long long v) {
    Key(k);
    Int(v);
  }
  void Number(const char* k, double v) {
    Key(k);
    Number(v);
  }
  void String(const char* k, const std::string& v) {
    Key(k);
    String(v);
  }
  template <typename T>
  void Ints(const char* k, const std::vector<T>& v) {
    Key(k);
    Ints(v);
  }
  void Numbers(const char* k, const std::vector<double>& v) {
    Key(k);
    Numbers(v);
  }
  // Optional members, as tinygltf leaves them out: an index only when set (>= 0), an array
  // only when it has values.
  void IndexIfSet(const char* k, int v) {
    if (v >= 0) Int(k, v);
  }
  template <typename T>
  void IntsIfAny(const char* k, const std::vector<T>& v) {
    if (!v.empty()) Ints(k, v);
  }
  void NumbersIfAny(const char* k, const std::vector<double>& v) {
    if (!v.empty()) Numbers(k, v);
  }

 private:
  void Comma() {
    if (!first_) Char(',');
    first_ = false;
  }
  std::string* out_;
  bool first_ = true;
};

const char* AccessorType(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return "SCALAR";
    case TINYGLTF_TYPE_VEC2:
      return "VEC2";
    case TINYGLTF_TYPE_VEC3:
      return "VEC3";
    case TINYGLTF_TYPE_VEC4:
      return "VEC4";
    case TINYGLTF_TYPE_MAT4:
      return "MAT4";
    default:
      throw Error("glTF export: an accessor of a type the writer does not know");
  }
}

// The JSON of `model`; `uri` non-empty names the buffer's file (.gltf with a .bin beside it).
std::string ModelJson(const tinygltf::Model& model, const std::string& uri) {
  std::string out;
  out.reserve(4096 + 160 * model.accessors.size() + 120 * model.nodes.size());
  JsonWriter w(&out);
  // Top-level arrays of objects, written only when not empty.
  // An array of objects, one per item; `objects` leaves an empty one out, as tinygltf does for
  // the top-level arrays.
  auto array = [&w](const char* key, const auto& items, auto&& write) {
    w.Key(key);
    w.Open('[');
    for (const auto& item : items) {
      w.Open('{');
      write(item);
      w.Close('}');
    }
    w.Close(']');
  };
  auto objects = [&array](const char* key, const auto& items, auto&& write) {
    if (!items.empty()) array(key, items, write);
  };
  w.Open('{');
  objects("accessors", model.accessors, [&](const tinygltf::Accessor& a) {
    w.Int("bufferView", a.bufferView);
    if (a.byteOffset != 0) w.Int("byteOffset", static_cast<long long>(a.byteOffset));
    w.Int("componentType", a.componentType);
    w.Int("count", static_cast<long long>(a.count));
    w.NumbersIfAny("max", a.maxValues);
    w.NumbersIfAny("min", a.minValues);
    w.String("type", AccessorType(a.type));
  });
  objects("animations", model.animations, [&](const tinygltf::Animation& anim) {
    array("channels", anim.channels, [&](const tinygltf::AnimationChannel& ch) {
      w.Int("sampler", ch.sampler);
      w.Key("target");
      w.Open('{');
      w.Int("node", ch.target_node);
      w.String("path", ch.target_path);
      w.Close('}');
    });
    w.String("name", anim.name);
    array("samplers", anim.samplers, [&](const tinygltf::AnimationSampler& sm) {
      w.Int("input", sm.input);
      w.String("interpolation", sm.interpolation);
      w.Int("output", sm.output);
    });
  });
  w.Key("asset");
  w.Open('{');
  w.String("generator", model.asset.generator);
  w.String("version", model.asset.version);
  w.Close('}');
  objects("bufferViews", model.bufferViews, [&](const tinygltf::BufferView& v) {
    w.Int("buffer", v.buffer);
    w.Int("byteLength", static_cast<long long>(v.byteLength));
    if (v.byteOffset != 0) w.Int("byteOffset", static_cast<long long>(v.byteOffset));
    if (v.target != 0) w.Int("target", v.target);
  });
  objects("buffers", model.buffers, [&](const tinygltf::Buffer& b) {
    w.Int("byteLength", static_cast<long long>(b.data.size()));
    if (!b.name.empty()) w.String("name", b.name);
    if (!uri.empty()) w.String("uri", uri);
  });
  objects("materials", model.materials, [&](const tinygltf::Material& m) {
    w.String("name", m.name);
    w.Key("pbrMetallicRoughness");
    w.Open('{');
    w.Numbers("baseColorFactor", m.pbrMetallicRoughness.baseColorFactor);
    w.Number("metallicFactor", m.pbrMetallicRoughness.metallicFactor);
    w.Number("roughnessFactor", m.pbrMetallicRoughness.roughnessFactor);
    w.Close('}');
  });
  objects("meshes", model.meshes, [&](const tinygltf::Mesh& mesh) {
    w.String("name", mesh.name);
    array("primitives", mesh.primitives, [&](const tinygltf::Primitive& prim) {
      w.Key("attributes");
      w.Open('{');
      for (const auto& [name, a] : prim.attributes) w.Int(name.c_str(), a);  // a std::map: sorted
      w.Close('}');
      w.IndexIfSet("indices", prim.indices);
      w.IndexIfSet("material", prim.material);
      w.Int("mode", prim.mode);
    });
  });
  objects("nodes", model.nodes, [&](const tinygltf::Node& n) {
    w.IntsIfAny("children", n.children);
    w.IndexIfSet("mesh", n.mesh);
    w.String("name", n.name);
    w.NumbersIfAny("rotation", n.rotation);
    w.IndexIfSet("skin", n.skin);
    w.NumbersIfAny("translation", n.translation);
  });
  w.Int("scene", model.defaultScene);
  objects("scenes", model.scenes, [&](const tinygltf::Scene& sc) {
    w.String("name", sc.name);
    w.Ints("nodes", sc.nodes);
  });
  objects("skins", model.skins, [&](const tinygltf::Skin& sk) {
    w.IndexIfSet("inverseBindMatrices", sk.inverseBindMatrices);
    w.Ints("joints", sk.joints);
    w.String("name", sk.name);
    w.IndexIfSet("skeleton", sk.skeleton);
  });
  w.Close('}');
  return out;
}

// The GLB bytes of the model.
std::string ToGlb(const tinygltf::Model& model) {
  const auto& data = model.buffers[0].data;
  return detail::AssembleGlb(ModelJson(model, ""), data.data(), data.size());
}

// Percent-encodes what a relative URI reference may not hold literally.
std::string UriEncode(const std::string& name) {
  static const char* hex = "0123456789ABCDEF";
  std::string out;
  for (unsigned char ch : name) {
    if (std::isalnum(ch) || ch == '-' || ch == '_' || ch == '.' || ch == '~') {
      out += static_cast<char>(ch);
    } else {
      out += '%';
      out += hex[ch >> 4];
      out += hex[ch & 15];
    }
  }
  return out;
}

}  // namespace

double GuessUnitsToMetres(const Skeleton& skeleton) {
  if (skeleton.num_joints() == 0) return 1.0;
  std::vector<Vector3d> rest(skeleton.num_joints());
  Vector3d lo = Vector3d::Constant(std::numeric_limits<double>::infinity());
  Vector3d hi = -lo;
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    const int p = skeleton.parents[j];
    // Roots' own offsets place the character in the world; the body's size is what counts.
    rest[j] = p < 0 ? Vector3d::Zero() : Vector3d(rest[p] + skeleton.offsets[j]);
    lo = lo.cwiseMin(rest[j]);
    hi = hi.cwiseMax(rest[j]);
  }
  // The rest pose's largest extent stands for the height (a T-pose's arm span is about as
  // long); sizes no human unit explains keep the old rule: over 4 units is not metres.
  const double size = (hi - lo).maxCoeff();
  const LengthUnit unit = GuessLengthUnit(size);
  if (unit.to_metres > 0) return unit.to_metres;
  return size > 4.0 ? 0.01 : 1.0;
}

Eigen::Quaterniond GltfZUpToYUp() {
  return Eigen::Quaterniond(Eigen::AngleAxisd(-0.5 * 3.14159265358979323846, Vector3d::UnitX()));
}

std::string ExportGltfString(const Skeleton& skeleton, const std::vector<GltfClip>& clips,
                             const GltfOptions& options, bool binary, const std::string& bin_uri,
                             std::string* bin) {
  const tinygltf::Model model = BuildModel(skeleton, clips, options);
  ValidateModel(model);  // before any byte is serialized or written
  if (binary) return ToGlb(model);
  if (bin == nullptr) {
    // Self-contained .gltf: the buffer as a base64 data URI.
    std::ostringstream out;
    tinygltf::TinyGLTF writer;
    if (!writer.WriteGltfSceneToStream(&model, out, true, false))
      throw Error("glTF export: tinygltf could not serialize the model");
    return std::move(out).str();
  }
  if (bin_uri.empty()) throw UsageError("glTF export: an external buffer needs a URI");
  const auto& data = model.buffers[0].data;
  bin->assign(reinterpret_cast<const char*>(data.data()), data.size());
  // Indented, as a .gltf is the form people open in an editor.
  return nlohmann::json::parse(ModelJson(model, bin_uri)).dump(1) + "\n";
}

void ExportGltfFile(const std::string& path, const Skeleton& skeleton,
                    const std::vector<GltfClip>& clips, const GltfOptions& options) {
  const std::string ext = LowerExtension(path);
  if (ext == ".glb") {
    WriteFileAtomic(path, ExportGltfString(skeleton, clips, options, true));
  } else if (ext == ".gltf") {
    const std::string bin_path = path.substr(0, path.size() - ext.size()) + ".bin";
    const std::size_t slash = bin_path.find_last_of('/');
    const std::string bin_name = slash == std::string::npos ? bin_path : bin_path.substr(slash + 1);
    std::string bin;
    const std::string json =
        ExportGltfString(skeleton, clips, options, false, UriEncode(bin_name), &bin);
    WriteFileAtomic(bin_path, bin);  // first, so the .gltf never names a missing buffer
    WriteFileAtomic(path, json);
  } else {
    throw UsageError(path + ": glTF output needs a .glb or .gltf extension");
  }
}

void ExportGltf(const std::string& path, const Skeleton& skeleton,
                const std::vector<GltfClip>& clips, const GltfOptions& options) {
  ExportGltfFile(path, skeleton, clips, options);
}

void ExportGltf(const std::string& path, const Skeleton& skeleton, const Motion& motion,
                const GltfOptions& options) {
  ExportGltfFile(path, skeleton, {GltfClip{"clip", motion}}, options);
}

}  // namespace mocap
