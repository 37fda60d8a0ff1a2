// An independent glTF reader for the tests: the .glb chunks, float accessors, an animation's
// keys as node transforms, and the node tree's world transforms. Written for the tests alone, so
// that files the library writes or reads are judged by code that is not the library's.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mocap/io.h"

namespace mocap_test {

using json = nlohmann::json;

struct Glb {
  json doc;
  std::string bin;
};

inline std::uint32_t U32(const std::string& s, std::size_t at) {
  std::uint32_t v;
  std::memcpy(&v, s.data() + at, 4);
  return v;
}

inline Glb ParseGlb(const std::string& bytes) {
  Glb g;
  EXPECT_EQ(bytes.substr(0, 4), "glTF");
  EXPECT_EQ(U32(bytes, 8), bytes.size()) << "the header's length is the file's";
  const std::size_t jl = U32(bytes, 12);
  g.doc = json::parse(bytes.substr(20, jl));
  if (20 + jl + 8 <= bytes.size()) g.bin = bytes.substr(20 + jl + 8, U32(bytes, 20 + jl));
  return g;
}

inline Glb LoadGlb(const std::string& path) { return ParseGlb(mocap::ReadFileToString(path)); }

inline std::vector<float> Floats(const Glb& g, int accessor) {
  const json& a = g.doc["accessors"][accessor];
  EXPECT_EQ(a["componentType"], 5126);
  const json& v = g.doc["bufferViews"][a["bufferView"].get<int>()];
  const std::map<std::string, int> width = {{"SCALAR", 1}, {"VEC3", 3}, {"VEC4", 4}};
  const std::size_t n = a["count"].get<std::size_t>() * width.at(a["type"]);
  const std::size_t at = v.value("byteOffset", 0) + a.value("byteOffset", 0);
  EXPECT_LE(at + n * 4, v.value("byteOffset", 0) + v["byteLength"].get<std::size_t>());
  std::vector<float> out(n);
  std::memcpy(out.data(), g.bin.data() + at, n * 4);
  return out;
}

struct NodeTrs {
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Quaterniond r = Eigen::Quaterniond::Identity();
  Eigen::Vector3d s = Eigen::Vector3d::Ones();
};

// World transform of every node at key `key` of animation `anim` (-1: the rest pose).
inline std::vector<Eigen::Affine3d> NodeWorld(const Glb& g, int anim, int key) {
  const json& nodes = g.doc["nodes"];
  const int n = static_cast<int>(nodes.size());
  std::vector<NodeTrs> trs(n);
  std::vector<int> parent(n, -1);
  for (int i = 0; i < n; ++i) {
    const json& node = nodes[i];
    if (node.contains("translation"))
      for (int a = 0; a < 3; ++a) trs[i].t[a] = node["translation"][a];
    if (node.contains("rotation"))
      trs[i].r = Eigen::Quaterniond(node["rotation"][3], node["rotation"][0], node["rotation"][1],
                                    node["rotation"][2]);
    if (node.contains("scale"))
      for (int a = 0; a < 3; ++a) trs[i].s[a] = node["scale"][a];
    for (const auto& c : node.value("children", json::array())) parent[c.get<int>()] = i;
  }
  std::vector<Eigen::Affine3d> matrix_of(n, Eigen::Affine3d::Identity());
  if (anim >= 0) {
    const json& a = g.doc["animations"][anim];
    // Key `key` is a key of the animation's longest input; a sampler with other key times (a
    // constant channel's two) is read at that key's time, linearly between its own keys.
    std::vector<float> clock;
    for (const auto& smp : a["samplers"]) {
      const auto t = Floats(g, smp["input"]);
      if (t.size() > clock.size()) clock = t;
    }
    for (const auto& ch : a["channels"]) {
      const json& smp = a["samplers"][ch["sampler"].get<int>()];
      const std::vector<float> out = Floats(g, smp["output"]);
      const std::vector<float> times = Floats(g, smp["input"]);
      const int node = ch["target"]["node"];
      const std::string what = ch["target"]["path"];
      EXPECT_FALSE(nodes[node].contains("matrix")) << "glTF animates no matrix node: " << node;
      std::size_t k0 = static_cast<std::size_t>(key), k1 = k0;
      double u = 0;
      if (times.size() != clock.size()) {
        const double t = clock.at(k0);
        k0 = 0;
        while (k0 + 1 < times.size() && times[k0 + 1] <= t) ++k0;
        k1 = std::min(k0 + 1, times.size() - 1);
        if (k1 != k0) u = (t - times[k0]) / (times[k1] - times[k0]);
      }
      auto vec3 = [&] {
        return Eigen::Vector3d((1 - u) * out[k0 * 3] + u * out[k1 * 3],
                               (1 - u) * out[k0 * 3 + 1] + u * out[k1 * 3 + 1],
                               (1 - u) * out[k0 * 3 + 2] + u * out[k1 * 3 + 2]);
      };
      if (what == "rotation") {
        const Eigen::Quaterniond q0(out[k0 * 4 + 3], out[k0 * 4], out[k0 * 4 + 1], out[k0 * 4 + 2]);
        const Eigen::Quaterniond q1(out[k1 * 4 + 3], out[k1 * 4], out[k1 * 4 + 1], out[k1 * 4 + 2]);
        trs[node].r = q0.normalized().slerp(u, q1.normalized());
      }
      if (what == "scale") trs[node].s = vec3();
      if (what == "translation") trs[node].t = vec3();
    }
  }
  std::vector<Eigen::Affine3d> world(n);
  std::vector<char> done(n, 0);
  std::function<const Eigen::Affine3d&(int)> get = [&](int i) -> const Eigen::Affine3d& {
    if (!done[i]) {
      Eigen::Affine3d local = Eigen::Affine3d::Identity();
      if (nodes[i].contains("matrix")) {
        Eigen::Matrix4d m;
        for (int c = 0; c < 4; ++c)
          for (int r = 0; r < 4; ++r) m(r, c) = nodes[i]["matrix"][c * 4 + r];
        local.matrix() = m;
      } else {
        local.translate(trs[i].t);
        local.rotate(trs[i].r);
        local.scale(trs[i].s);
      }
      world[i] = parent[i] >= 0 ? Eigen::Affine3d(get(parent[i]) * local) : local;
      done[i] = 1;
    }
    return world[i];
  };
  for (int i = 0; i < n; ++i) get(i);
  return world;
}

inline int NodeNamed(const Glb& g, const std::string& name) {
  const json& nodes = g.doc["nodes"];
  // Skin joints first: RobotExpressive has meshes named like its joints.
  for (const auto& skin : g.doc["skins"])
    for (const auto& j : skin["joints"])
      if (nodes[j.get<int>()].value("name", "") == name) return j.get<int>();
  return -1;
}

}  // namespace mocap_test
