// FBX, glTF and COLLADA clips through assimp, sampled into a BvhDocument (scene.h).
#include "mocap/scene.h"

#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "mocap/error.h"
#include "mocap/io.h"
#include "mocap/rotation.h"

namespace mocap {

using Eigen::Affine3d;
using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;

namespace {

Affine3d ToEigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d e;
  e << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3,
      m.d4;
  Affine3d a;
  a.matrix() = e;
  return a;
}

template <typename Key>
std::size_t Segment(const Key* keys, unsigned n, double t) {
  // The last key at or before t (0 before the first).
  std::size_t lo = 0, hi = n;
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    if (keys[mid].mTime <= t)
      lo = mid;
    else
      hi = mid;
  }
  return lo;
}

Vector3d SampleVector(const aiVectorKey* keys, unsigned n, double t) {
  const std::size_t i = Segment(keys, n, t);
  const aiVector3D& a = keys[i].mValue;
  if (i + 1 >= n || t <= keys[i].mTime) return Vector3d(a.x, a.y, a.z);
  const aiVector3D& b = keys[i + 1].mValue;
  const double span = keys[i + 1].mTime - keys[i].mTime;
  const double u = span > 0 ? std::clamp((t - keys[i].mTime) / span, 0.0, 1.0) : 0.0;
  return Vector3d(a.x, a.y, a.z) * (1 - u) + Vector3d(b.x, b.y, b.z) * u;
}

Quaterniond SampleRotation(const aiQuatKey* keys, unsigned n, double t) {
  const std::size_t i = Segment(keys, n, t);
  const aiQuaternion& a = keys[i].mValue;
  const Quaterniond qa(a.w, a.x, a.y, a.z);
  if (i + 1 >= n || t <= keys[i].mTime) return qa.normalized();
  const aiQuaternion& b = keys[i + 1].mValue;
  const double span = keys[i + 1].mTime - keys[i].mTime;
  const double u = span > 0 ? std::clamp((t - keys[i].mTime) / span, 0.0, 1.0) : 0.0;
  return qa.normalized().slerp(u, Quaterniond(b.w, b.x, b.y, b.z).normalized());
}

// Whether a channel holds one pose for its whole span: every key of each kind the same as its
// first, to float precision.
bool HoldsOnePose(const aiNodeAnim* ch) {
  const auto same = [](const aiVector3D& a, const aiVector3D& b) {
    return (a - b).Length() <= 1e-6f * (1.0f + a.Length());
  };
  for (unsigned k = 1; k < ch->mNumPositionKeys; ++k)
    if (!same(ch->mPositionKeys[k].mValue, ch->mPositionKeys[0].mValue)) return false;
  for (unsigned k = 1; k < ch->mNumScalingKeys; ++k)
    if (!same(ch->mScalingKeys[k].mValue, ch->mScalingKeys[0].mValue)) return false;
  if (ch->mNumRotationKeys > 1) {
    const aiQuaternion& a = ch->mRotationKeys[0].mValue;
    const Quaterniond q0 = Quaterniond(a.w, a.x, a.y, a.z).normalized();
    for (unsigned k = 1; k < ch->mNumRotationKeys; ++k) {
      const aiQuaternion& b = ch->mRotationKeys[k].mValue;
      if (std::abs(q0.dot(Quaterniond(b.w, b.x, b.y, b.z).normalized())) < 1 - 1e-9) return false;
    }
  }
  return true;
}

double SnapFps(double fps) {
  for (double r : {24.0, 25.0, 30.0, 50.0, 60.0, 100.0, 120.0})
    if (std::abs(fps - r) < 1e-6 * r) return r;
  return fps;
}

struct SceneNode {
  const aiNode* node;
  int parent;
  std::string name;
};

bool HasSceneExtension(const std::string& path) {
  const std::string ext = LowerExtension(path);
  return ext == ".fbx" || ext == ".gltf" || ext == ".glb" || ext == ".dae";
}

}  // namespace

bool SplitSceneAnimation(const std::string& path, std::string* file, std::string* animation) {
  *file = path;
  animation->clear();
  const std::size_t hash = path.rfind('#');
  std::error_code ec;
  if (hash == std::string::npos || hash + 1 >= path.size() || std::filesystem::exists(path, ec) ||
      !HasSceneExtension(path.substr(0, hash)))
    return false;
  *file = path.substr(0, hash);
  *animation = path.substr(hash + 1);
  return true;
}

bool IsSceneFile(const std::string& path) {
  std::string file, animation;
  SplitSceneAnimation(path, &file, &animation);
  return HasSceneExtension(file);
}

BvhDocument ImportScene(const std::string& path_given, const SceneImportOptions& options_given,
                        SceneImportReport* report) {
  SceneImportOptions options = options_given;
  std::string path, fragment;
  if (SplitSceneAnimation(path_given, &path, &fragment)) {
    if (!options.animation.empty() && options.animation != fragment)
      throw UsageError(path_given + ": two animations asked for, '" + fragment + "' and '" +
                       options.animation + "'");
    options.animation = fragment;
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw IoError(path + ": cannot open (no such file)");
  Assimp::Importer importer;
  // Fold FBX pivots into the nodes where assimp can; the helpers it still makes are folded below.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_PRESERVE_PIVOTS, false);
  // COLLADA joints by their names (Blender writes id "Armature_Hips", name "Hips"), as the other
  // formats and the retargeting presets name them.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_USE_COLLADA_NAMES, true);
  // No dummy mesh "skinned" to every node of a file without meshes (assimp makes one so that a
  // bare skeleton can be viewed): its bones would make joints of the nodes above the skeleton.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_NO_SKELETON_MESHES, true);
  const aiScene* scene = importer.ReadFile(path, aiProcess_ValidateDataStructure);
  if (!scene || !scene->mRootNode)
    throw Error(path + ": assimp cannot read it: " + importer.GetErrorString());
  SceneImportReport r;
  {
    const std::string ext = LowerExtension(path);
    r.format = ext == ".fbx" ? "FBX" : ext == ".dae" ? "COLLADA" : "glTF";
  }

  // The node tree, parents first.
  std::vector<SceneNode> nodes;
  std::vector<std::pair<const aiNode*, int>> stack = {{scene->mRootNode, -1}};
  while (!stack.empty()) {
    const auto [n, parent] = stack.back();
    stack.pop_back();
    nodes.push_back({n, parent, n->mName.C_Str()});
    const int self = static_cast<int>(nodes.size()) - 1;
    for (unsigned c = n->mNumChildren; c-- > 0;) stack.push_back({n->mChildren[c], self});
  }
  std::map<std::string, int> by_name;
  // assimp binds channels and bones to nodes by name. Where names repeat, the name means the
  // first node in tree order that holds no mesh, else the first: RobotExpressive has a mesh node
  // "Torso" under the hips and the joint "Torso" under the abdomen, and the animations move the
  // joint (Blender's glTF importer, which binds by node index, agrees).
  for (int i = static_cast<int>(nodes.size()) - 1; i >= 0; --i) {
    const auto it = by_name.find(nodes[i].name);
    if (it == by_name.end() || nodes[i].node->mNumMeshes == 0 ||
        nodes[it->second].node->mNumMeshes != 0)
      by_name[nodes[i].name] = i;
  }

  // The animation.
  const aiAnimation* anim = nullptr;
  for (unsigned a = 0; a < scene->mNumAnimations; ++a)
    r.animations.push_back(scene->mAnimations[a]->mName.C_Str());
  if (!options.animation.empty()) {
    for (unsigned a = 0; a < scene->mNumAnimations && !anim; ++a)
      if (r.animations[a] == options.animation || std::to_string(a) == options.animation)
        anim = scene->mAnimations[a];
    if (!anim) {
      std::string names;
      for (std::size_t a = 0; a < r.animations.size(); ++a)
        names += (a ? ", " : "") + std::to_string(a) + " \"" + r.animations[a] + "\"";
      throw Error(path + ": no animation '" + options.animation + "' (it has " +
                  (names.empty() ? std::string("none") : names) + ")");
    }
  } else if (scene->mNumAnimations > 0) {
    anim = scene->mAnimations[0];
  }
  if (anim) r.animation = anim->mName.C_Str();

  // Joints: animated or skinned nodes, not assimp's pivot helpers; End Sites: mesh-less leaves
  // below them.
  const auto helper = [](const std::string& name) {
    return name.find("$AssimpFbx$") != std::string::npos;
  };
  std::vector<const aiNodeAnim*> channel(nodes.size(), nullptr);
  std::vector<char> joint(nodes.size(), 0);
  if (anim)
    for (unsigned c = 0; c < anim->mNumChannels; ++c) {
      const auto it = by_name.find(anim->mChannels[c]->mNodeName.C_Str());
      if (it == by_name.end()) continue;
      channel[it->second] = anim->mChannels[c];
      joint[it->second] = !helper(it->first);
    }
  std::vector<char> skinned(nodes.size(), 0);
  for (unsigned m = 0; m < scene->mNumMeshes; ++m)
    for (unsigned b = 0; b < scene->mMeshes[m]->mNumBones; ++b) {
      const auto it = by_name.find(scene->mMeshes[m]->mBones[b]->mName.C_Str());
      if (it != by_name.end() && !helper(it->first)) joint[it->second] = skinned[it->second] = 1;
    }
  // A helper's animation belongs to the joint below it: the joint is one even if only its
  // helper is animated.
  for (std::size_t i = 0; i < nodes.size(); ++i)
    if (!joint[i] && !helper(nodes[i].name)) {
      for (int p = nodes[i].parent; p >= 0 && helper(nodes[p].name); p = nodes[p].parent)
        if (channel[p]) joint[i] = 1;
    }
  // An FBX Null node (assimp's IsNull: not a bone) above every joint, whose channel holds one
  // pose for the whole clip and that no mesh is skinned to, is not a joint: it is folded into the
  // joints below it at that pose, as an unanimated node is. Blender's FBX export keys the
  // armature object on every frame, with the turn between its axes and the file's, so without
  // this each of its files would gain a root joint named after the armature. A bone that holds
  // still (Bandai's joint_Root) stays a joint.
  {
    std::vector<char> joint_below(nodes.size(), 0);
    for (int i = static_cast<int>(nodes.size()) - 1; i > 0; --i)
      if (nodes[i].parent >= 0) joint_below[nodes[i].parent] |= joint_below[i] || joint[i];
    std::vector<char> joint_above(nodes.size(), 0);
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      const int p = nodes[i].parent;
      joint_above[i] = p >= 0 && (joint_above[p] || joint[p]);
      bool null = false;
      if (joint[i] && channel[i] && !skinned[i] && !joint_above[i] && joint_below[i] &&
          nodes[i].node->mMetaData && nodes[i].node->mMetaData->Get("IsNull", null) && null &&
          HoldsOnePose(channel[i]))
        joint[i] = 0;
    }
  }
  std::vector<int> nearest(nodes.size(), -1);  // nearest joint at or above each node
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const int p = nodes[i].parent;
    nearest[i] = joint[i] ? static_cast<int>(i) : (p >= 0 ? nearest[p] : -1);
  }
  std::vector<char> end_site(nodes.size(), 0);
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const int p = nodes[i].parent;
    if (!joint[i] && p >= 0 && joint[p] && nodes[i].node->mNumChildren == 0 &&
        nodes[i].node->mNumMeshes == 0 && !helper(nodes[i].name))
      end_site[i] = 1;
  }
  // Nodes with a joint below them (children come after their parents in `nodes`).
  std::vector<char> below(nodes.size(), 0);
  for (int i = static_cast<int>(nodes.size()) - 1; i > 0; --i)
    if (nodes[i].parent >= 0) below[nodes[i].parent] |= below[i] || joint[i];
  std::vector<int> kept;  // node of each document joint
  std::vector<int> doc_of(nodes.size(), -1);
  for (std::size_t i = 0; i < nodes.size(); ++i)
    if (joint[i] || end_site[i]) {
      doc_of[i] = static_cast<int>(kept.size());
      kept.push_back(static_cast<int>(i));
    } else if (nearest[i] >= 0 && below[i]) {
      r.folded.push_back(nodes[i].name);
    }
  if (kept.empty())
    throw Error(path + ": no node is animated or skinned, so there is no skeleton to read (" +
                std::to_string(nodes.size()) + " nodes, " + std::to_string(r.animations.size()) +
                " animations)");

  // Frames.
  const double tps = anim && anim->mTicksPerSecond > 0 ? anim->mTicksPerSecond : 25.0;
  double fps = options.fps;
  if (fps <= 0 && anim) {
    const aiNodeAnim* densest = nullptr;
    unsigned most = 0;
    for (unsigned c = 0; c < anim->mNumChannels; ++c) {
      const aiNodeAnim* ch = anim->mChannels[c];
      const unsigned n = std::max(ch->mNumRotationKeys, ch->mNumPositionKeys);
      if (n > most) {
        most = n;
        densest = ch;
      }
    }
    // The frame time: the densest channel's span over its key count when its keys are evenly
    // spaced (to 1%), else the median spacing; a rate within 1e-6 of a round one is that one
    // (float key times), a file's own rounded frame time (0.016667 s) is kept as it is.
    std::vector<double> times;
    if (densest) {
      const bool rot = densest->mNumRotationKeys >= densest->mNumPositionKeys;
      for (unsigned k = 0; k < most; ++k)
        times.push_back((rot ? densest->mRotationKeys[k].mTime : densest->mPositionKeys[k].mTime) /
                        tps);
    }
    if (times.size() >= 2 && times.back() > times.front()) {
      const double even = (times.back() - times.front()) / (times.size() - 1);
      std::vector<double> gaps;
      bool uniform = true;
      for (std::size_t k = 1; k < times.size(); ++k) {
        gaps.push_back(times[k] - times[k - 1]);
        uniform = uniform && std::abs(gaps.back() - even) < 0.01 * even;
      }
      std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
      fps = SnapFps(1.0 / (uniform ? even : gaps[gaps.size() / 2]));
    } else {
      fps = 30.0;
    }
  }
  if (fps <= 0) fps = 30.0;
  if (!(fps > 0 && fps <= 1.0 / kBvhMinFrameTime))
    throw Error(path + ": a frame rate of " + std::to_string(fps) + " fps cannot be written");
  // From the first key to the last (a glTF clip whose keys start at 0.033 s holds its first pose
  // until then: the document starts at that key).
  double start = std::numeric_limits<double>::infinity(), end = 0.0;
  if (anim)
    for (unsigned c = 0; c < anim->mNumChannels; ++c) {
      const aiNodeAnim* ch = anim->mChannels[c];
      if (ch->mNumPositionKeys)
        start = std::min(start, ch->mPositionKeys[0].mTime),
        end = std::max(end, ch->mPositionKeys[ch->mNumPositionKeys - 1].mTime);
      if (ch->mNumRotationKeys)
        start = std::min(start, ch->mRotationKeys[0].mTime),
        end = std::max(end, ch->mRotationKeys[ch->mNumRotationKeys - 1].mTime);
      if (ch->mNumScalingKeys)
        start = std::min(start, ch->mScalingKeys[0].mTime),
        end = std::max(end, ch->mScalingKeys[ch->mNumScalingKeys - 1].mTime);
    }
  if (!std::isfinite(start)) start = 0.0;
  end = std::max(end, start);
  const double duration = anim ? (end - start) / tps : 0.0;
  const int frames = anim ? static_cast<int>(std::lround(duration * fps)) + 1 : 1;
  r.fps = fps;

  // World transforms of the kept joints, every frame.
  const int nj = static_cast<int>(kept.size());
  std::vector<Quaterniond> wrot(static_cast<std::size_t>(frames) * nj);
  std::vector<Vector3d> wpos(static_cast<std::size_t>(frames) * nj);
  std::vector<Affine3d> world(nodes.size());
  // Each node's own transform, and for an animated one the parts its channel has no keys for,
  // read once: only the channels change from frame to frame.
  struct Still {
    Affine3d local;
    Vector3d p, s;
    Quaterniond q;
  };
  std::vector<Still> still(nodes.size());
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    still[i].local = ToEigen(nodes[i].node->mTransformation);
    aiVector3D s0, p0;
    aiQuaternion r0;
    nodes[i].node->mTransformation.Decompose(s0, r0, p0);
    still[i].p = Vector3d(p0.x, p0.y, p0.z);
    still[i].s = Vector3d(s0.x, s0.y, s0.z);
    still[i].q = Quaterniond(r0.w, r0.x, r0.y, r0.z).normalized();
  }
  for (int f = 0; f < frames; ++f) {
    const double t = start + f / fps * tps;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      Affine3d local = still[i].local;
      if (const aiNodeAnim* ch = channel[i]) {
        // A channel replaces the node's transform; a component without keys keeps the node's.
        const Vector3d p = ch->mNumPositionKeys
                               ? SampleVector(ch->mPositionKeys, ch->mNumPositionKeys, t)
                               : still[i].p;
        const Quaterniond q = ch->mNumRotationKeys
                                  ? SampleRotation(ch->mRotationKeys, ch->mNumRotationKeys, t)
                                  : still[i].q;
        const Vector3d s = ch->mNumScalingKeys
                               ? SampleVector(ch->mScalingKeys, ch->mNumScalingKeys, t)
                               : still[i].s;
        local = Affine3d::Identity();
        local.translate(p);
        local.rotate(q);
        local.scale(s);
      }
      world[i] = nodes[i].parent >= 0 ? Affine3d(world[nodes[i].parent] * local) : local;
    }
    for (int j = 0; j < nj; ++j) {
      const std::size_t at = static_cast<std::size_t>(f) * nj + j;
      wrot[at] = NearestRotation(world[kept[j]].linear());
      wpos[at] = world[kept[j]].translation();
      if (!wpos[at].allFinite() || !wrot[at].coeffs().allFinite())
        throw Error(path + ": node '" + nodes[kept[j]].name +
                    "' has a transform that is not finite at frame " + std::to_string(f + 1));
    }
  }

  // The document: each joint's rotation and offset from its skeleton parent's world transform.
  std::vector<int> parent(nj, -1);
  for (int j = 0; j < nj; ++j) {
    const int p = nodes[kept[j]].parent;
    parent[j] = p >= 0 && nearest[p] >= 0 ? doc_of[nearest[p]] : -1;
  }
  Motion m = Motion::Zero(frames, nj, 1.0 / fps);
  for (int f = 0; f < frames; ++f)
    for (int j = 0; j < nj; ++j) {
      const std::size_t at = static_cast<std::size_t>(f) * nj + j;
      if (parent[j] < 0) {
        m.rotation(f, j) = wrot[at];
        m.translation(f, j) = wpos[at];
      } else {
        const std::size_t pa = static_cast<std::size_t>(f) * nj + parent[j];
        m.rotation(f, j) = (wrot[pa].conjugate() * wrot[at]).normalized();
        m.translation(f, j) = wrot[pa].conjugate() * (wpos[at] - wpos[pa]);
      }
    }
  double size = 0;
  for (int j = 0; j < nj; ++j)
    for (int k = 0; k < nj; ++k) size = std::max(size, (wpos[j] - wpos[k]).norm());
  BvhDocument layout;
  for (int j = 0; j < nj; ++j) {
    BvhJoint bj;
    bj.name = nodes[kept[j]].name.empty() ? "node" + std::to_string(kept[j]) : nodes[kept[j]].name;
    bj.parent = parent[j];
    bj.is_end_site = end_site[kept[j]] != 0;
    bj.offset = m.translation(0, j);
    bool moves = parent[j] < 0;
    for (int f = 1; f < frames && !moves; ++f)
      moves = (m.translation(f, j) - m.translation(0, j)).norm() > 1e-6 * std::max(size, 1e-9);
    if (!bj.is_end_site) {
      if (moves) bj.channels = {Channel::Xposition, Channel::Yposition, Channel::Zposition};
      for (Channel c : {Channel::Zrotation, Channel::Xrotation, Channel::Yrotation})
        bj.channels.push_back(c);
    }
    bj.first_channel = layout.num_channels;
    layout.num_channels += static_cast<int>(bj.channels.size());
    layout.joints.push_back(std::move(bj));
  }
  layout.frame_time = 1.0 / fps;
  layout.num_frames = 1;
  layout.values.assign(layout.num_channels, 0.0);
  BvhDocument doc = MotionOnDocument(layout, m);
  if (report) *report = std::move(r);
  return doc;
}

BvhDocument ReadMotionFile(const std::string& path, const BvhReadOptions& options,
                           SceneImportReport* report) {
  if (path == "-" || !IsSceneFile(path)) return ReadBvhFile(path, options);
  return ImportScene(path, {}, report);
}

}  // namespace mocap
