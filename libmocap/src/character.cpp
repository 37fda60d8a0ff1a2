// A skinned glTF character as a rig, and a motion written onto it as a new animation
// (character.h). The file is handled as JSON plus its binary chunk, never re-serialized through
// a model, so everything the motion does not touch keeps its bytes.
#include "mocap/character.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "detail/feet_level.h"
#include "detail/glb.h"
#include "mocap/bvh.h"
#include "mocap/canonical.h"
#include "mocap/error.h"
#include "mocap/features.h"
#include "mocap/fk.h"
#include "mocap/io.h"
#include "mocap/rotation.h"

namespace mocap {

using Eigen::Affine3d;
using Eigen::Matrix3d;
using Eigen::Matrix4d;
using Eigen::Quaterniond;
using Eigen::Vector3d;
// ordered_json: the output keeps the input's key order, so the file diffs as the few appended
// entries.
using json = nlohmann::ordered_json;

namespace {

using detail::GlbU32;
using detail::kGlbChunkBin;
using detail::kGlbChunkJson;
using detail::kGlbMagic;

// Line and column (1-based) of byte `at` of `text`.
void LineColumn(const std::string& text, std::size_t at, std::size_t* line, std::size_t* col) {
  *line = 1;
  *col = 1;
  for (std::size_t i = 0; i < at && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++*line;
      *col = 1;
    } else if ((static_cast<unsigned char>(text[i]) & 0xC0) != 0x80) {
      ++*col;
    }
  }
}

struct Glb {
  json doc;
  std::string bin;  // the BIN chunk's bytes (its padding included); empty when absent
  bool has_bin = false;
};

// The glTF JSON text of `path` (a .glb's JSON chunk or a .gltf file); errors at line and column.
json ParseGltfJson(const std::string& text, const std::string& path) {
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    std::size_t line, col;
    LineColumn(text, e.byte > 0 ? e.byte - 1 : 0, &line, &col);
    std::string msg = e.what();
    const auto cut = msg.find("]: ");
    throw ParseError(path, line, col,
                     "glTF JSON: " + (cut == std::string::npos ? msg : msg.substr(cut + 3)));
  }
}

// RFC 4648 base64 (and its URL-safe alphabet), as glTF data URIs carry buffers and images;
// false on a character outside it.
bool DecodeBase64(const std::string& in, std::size_t from, std::string* out) {
  auto value = [](char ch) -> int {
    if (ch >= 'A' && ch <= 'Z') return ch - 'A';
    if (ch >= 'a' && ch <= 'z') return ch - 'a' + 26;
    if (ch >= '0' && ch <= '9') return ch - '0' + 52;
    if (ch == '+' || ch == '-') return 62;
    if (ch == '/' || ch == '_') return 63;
    return -1;
  };
  out->clear();
  std::uint32_t acc = 0;
  int bits = 0;
  for (std::size_t i = from; i < in.size(); ++i) {
    const char ch = in[i];
    if (ch == '=') break;
    if (ch == '\r' || ch == '\n' || ch == ' ') continue;
    const int v = value(ch);
    if (v < 0) return false;
    acc = (acc << 6) | static_cast<std::uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out->push_back(static_cast<char>((acc >> bits) & 0xFF));
    }
  }
  return true;
}

// A URI reference of a .gltf (a data URI, or a path relative to the file, percent-encoded):
// its bytes, and a data URI's media type in *mime.
std::string UriBytes(const std::string& uri, const std::string& gltf_path, const std::string& where,
                     std::string* mime) {
  if (uri.rfind("data:", 0) == 0) {
    const auto comma = uri.find(',');
    const std::string head = uri.substr(5, comma == std::string::npos ? 0 : comma - 5);
    if (comma == std::string::npos || head.size() < 7 ||
        head.compare(head.size() - 7, 7, ";base64") != 0)
      throw Error(gltf_path + ": " + where + " is a data URI that is not base64");
    *mime = head.substr(0, head.size() - 7);
    std::string bytes;
    if (!DecodeBase64(uri, comma + 1, &bytes))
      throw Error(gltf_path + ": " + where + " is a data URI with a character that is not base64");
    return bytes;
  }
  if (uri.find("://") != std::string::npos)
    throw Error(gltf_path + ": " + where + " '" + uri +
                "' is not a file beside it; only relative paths and data URIs are read");
  const auto hex = [](char c) { return std::isxdigit(static_cast<unsigned char>(c)) != 0; };
  std::string rel;
  for (std::size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '%' && i + 2 < uri.size() && hex(uri[i + 1]) && hex(uri[i + 2])) {
      rel.push_back(static_cast<char>(std::stoi(uri.substr(i + 1, 2), nullptr, 16)));
      i += 2;
    } else {
      rel.push_back(uri[i]);
    }
  }
  const auto slash = gltf_path.find_last_of('/');
  const std::string file = (slash == std::string::npos ? "" : gltf_path.substr(0, slash + 1)) + rel;
  mime->clear();
  try {
    return ReadFileToString(file);
  } catch (const Error& e) {
    throw Error(gltf_path + ": " + where + " '" + uri + "': " + e.what());
  }
}

// A .gltf (JSON, its buffers and images in files beside it or in data URIs) packed as a .glb
// would hold it: one buffer, the BIN chunk, that every buffer view points into (each source
// buffer at a 4-byte boundary), and every image with a URI moved into a buffer view of its own.
Glb PackGltf(const std::string& text, const std::string& path) {
  const auto fail = [&](const std::string& what) { throw Error(path + ": " + what); };
  Glb glb;
  glb.doc = ParseGltfJson(text, path);
  json& doc = glb.doc;
  if (!doc.is_object()) fail("the glTF JSON is not an object");
  const json no_buffers = json::array();
  const json& buffers = doc.contains("buffers") ? doc["buffers"] : no_buffers;
  if (!buffers.is_array()) fail("\"buffers\" is not an array");
  std::vector<std::size_t> base;
  std::string mime;
  for (std::size_t b = 0; b < buffers.size(); ++b) {
    const std::string where = "buffers[" + std::to_string(b) + "]";
    if (!buffers[b].is_object() || !buffers[b].contains("uri") || !buffers[b]["uri"].is_string())
      fail(where + " has no uri: a .gltf keeps its buffers in files or data URIs");
    const std::string bytes =
        UriBytes(buffers[b]["uri"].get<std::string>(), path, where + ".uri", &mime);
    const std::size_t declared = buffers[b].value("byteLength", std::size_t{0});
    if (declared > bytes.size())
      fail(where + ".byteLength (" + std::to_string(declared) + ") is longer than its data (" +
           std::to_string(bytes.size()) + " bytes)");
    while (glb.bin.size() % 4) glb.bin.push_back('\0');
    base.push_back(glb.bin.size());
    glb.bin += bytes.substr(0, declared);
  }
  if (doc.contains("bufferViews")) {
    if (!doc["bufferViews"].is_array()) fail("\"bufferViews\" is not an array");
    for (std::size_t v = 0; v < doc["bufferViews"].size(); ++v) {
      json& view = doc["bufferViews"][v];
      const json& b = view.is_object() && view.contains("buffer") ? view["buffer"] : json();
      if (!b.is_number_integer() || b.get<long long>() < 0 ||
          b.get<long long>() >= static_cast<long long>(base.size()))
        fail("bufferViews[" + std::to_string(v) + "].buffer names a buffer that does not exist");
      const std::size_t offset =
          base[b.get<std::size_t>()] + view.value("byteOffset", std::size_t{0});
      view["buffer"] = 0;
      if (offset > 0) view["byteOffset"] = offset;
    }
  }
  if (doc.contains("images") && doc["images"].is_array()) {
    for (std::size_t i = 0; i < doc["images"].size(); ++i) {
      json& image = doc["images"][i];
      if (!image.is_object() || !image.contains("uri") || !image["uri"].is_string()) continue;
      const std::string uri = image["uri"].get<std::string>();
      const std::string bytes = UriBytes(uri, path, "images[" + std::to_string(i) + "].uri", &mime);
      if (mime.empty()) {
        const std::string ext = LowerExtension(uri);
        mime = ext == ".png"                     ? "image/png"
               : ext == ".jpg" || ext == ".jpeg" ? "image/jpeg"
               : ext == ".webp"                  ? "image/webp"
               : ext == ".ktx2"                  ? "image/ktx2"
                                                 : "";
      }
      if (mime.empty())
        fail("images[" + std::to_string(i) + "].uri '" + uri +
             "': its media type is not known from its name (png, jpeg, webp or ktx2)");
      while (glb.bin.size() % 4) glb.bin.push_back('\0');
      if (!doc.contains("bufferViews")) doc["bufferViews"] = json::array();
      doc["bufferViews"].push_back(
          {{"buffer", 0}, {"byteOffset", glb.bin.size()}, {"byteLength", bytes.size()}});
      glb.bin += bytes;
      image.erase("uri");
      image["bufferView"] = doc["bufferViews"].size() - 1;
      image["mimeType"] = mime;
    }
  }
  if (!glb.bin.empty() || !buffers.empty()) {
    // Buffer 0 stands for them all, its other properties (a name, extras) kept.
    json first = buffers.empty() ? json::object() : buffers[0];
    first.erase("uri");
    first["byteLength"] = glb.bin.size();
    doc["buffers"] = json::array({first});
    glb.has_bin = true;
  }
  return glb;
}

Glb ParseGlb(const std::string& bytes, const std::string& path) {
  const auto fail = [&](const std::string& what) { throw Error(path + ": " + what); };
  if (bytes.size() < 12 || GlbU32(bytes, 0) != kGlbMagic) {
    const auto first = bytes.find_first_not_of(" \t\r\n\xEF\xBB\xBF");
    if (first != std::string::npos && bytes[first] == '{') return PackGltf(bytes, path);
    fail("not a glTF character: neither binary glTF (.glb, the glTF magic) nor glTF JSON (.gltf)");
  }
  if (GlbU32(bytes, 4) != 2)
    fail("glTF binary version " + std::to_string(GlbU32(bytes, 4)) + "; only version 2 is read");
  const std::size_t length = GlbU32(bytes, 8);
  if (length > bytes.size())
    fail("truncated: the header says " + std::to_string(length) + " bytes, the file has " +
         std::to_string(bytes.size()));
  Glb glb;
  std::size_t at = 12;
  std::string json_text;
  int chunk = 0;
  while (at + 8 <= length) {
    const std::size_t len = GlbU32(bytes, at), type = GlbU32(bytes, at + 4);
    if (at + 8 + len > length)
      fail("chunk " + std::to_string(chunk) + " at byte " + std::to_string(at) +
           " runs past the end");
    if (chunk == 0 && type != kGlbChunkJson) fail("the first chunk is not JSON");
    if (chunk == 0) json_text = bytes.substr(at + 8, len);
    if (chunk == 1 && type == kGlbChunkBin) {
      glb.bin = bytes.substr(at + 8, len);
      glb.has_bin = true;
    }
    at += 8 + len;
    ++chunk;
  }
  if (chunk == 0) fail("no JSON chunk");
  glb.doc = ParseGltfJson(json_text, path);
  if (!glb.doc.is_object()) fail("the JSON chunk is not an object");
  return glb;
}

double Number(const json& v, const std::string& path, const std::string& where) {
  if (!v.is_number()) throw Error(path + ": " + where + " is not a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw Error(path + ": " + where + " is not finite");
  return d;
}

std::vector<double> Numbers(const json& node, const char* key, std::size_t n,
                            const std::string& path, const std::string& where) {
  const json& a = node[key];
  if (!a.is_array() || a.size() != n)
    throw Error(path + ": " + where + "." + key + " is not an array of " + std::to_string(n) +
                " numbers");
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = Number(a[i], path, where + "." + key);
  return out;
}

struct Trs {
  Vector3d t = Vector3d::Zero();
  Quaterniond r = Quaterniond::Identity();
  Vector3d s = Vector3d::Ones();
  bool from_matrix = false;
};

// A matrix as translation, rotation and (positive or negative) scale along its own axes.
Trs Decompose(const Matrix4d& m) {
  Trs trs;
  trs.t = m.block<3, 1>(0, 3);
  Matrix3d a = m.block<3, 3>(0, 0);
  for (int c = 0; c < 3; ++c) trs.s[c] = a.col(c).norm();
  if (a.determinant() < 0) trs.s[0] = -trs.s[0];
  for (int c = 0; c < 3; ++c)
    if (trs.s[c] != 0) a.col(c) /= trs.s[c];
  trs.r = Quaterniond(a).normalized();
  trs.from_matrix = true;
  return trs;
}

Affine3d Compose(const Trs& trs) {
  Affine3d m = Affine3d::Identity();
  m.translate(trs.t);
  m.rotate(trs.r);
  m.scale(trs.s);
  return m;
}

Trs NodeTrs(const json& node, const std::string& path, int index) {
  const std::string where = "nodes[" + std::to_string(index) + "]";
  if (node.contains("matrix")) {
    const auto v = Numbers(node, "matrix", 16, path, where);
    Matrix4d m;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) m(r, c) = v[c * 4 + r];
    return Decompose(m);
  }
  Trs trs;
  if (node.contains("translation")) {
    const auto v = Numbers(node, "translation", 3, path, where);
    trs.t = Vector3d(v[0], v[1], v[2]);
  }
  if (node.contains("rotation")) {
    const auto v = Numbers(node, "rotation", 4, path, where);
    trs.r = Quaterniond(v[3], v[0], v[1], v[2]);
    if (trs.r.norm() < 1e-9) throw Error(path + ": " + where + ".rotation is not a rotation");
    trs.r.normalize();
  }
  if (node.contains("scale")) {
    const auto v = Numbers(node, "scale", 3, path, where);
    trs.s = Vector3d(v[0], v[1], v[2]);
  }
  return trs;
}

// The rotation of a matrix whose columns carry the scale `s` (the node's own).
Quaterniond RotationOf(const Matrix3d& linear, const Vector3d& s) {
  Matrix3d a = linear;
  for (int c = 0; c < 3; ++c)
    if (s[c] != 0) a.col(c) /= s[c];
  // The nearest rotation: robust to the rounding of a chain of products.
  return NearestRotation(a);
}

}  // namespace

struct GltfCharacter::Impl {
  std::string path;
  Glb glb;
  int num_nodes = 0;
  std::vector<int> node_parent;      // glTF parent of each node, -1 for none
  std::vector<Trs> node_rest;        // local rest transform of each node
  std::vector<Affine3d> node_world;  // rest world transform of each node
  std::vector<int> node_joint;       // skeleton joint of a node, -1 when it is not a joint
  std::vector<int> node_owner;       // nearest joint at or above a node (skeleton index), or -1
  Skeleton skeleton;                 // glTF hierarchy
  std::vector<int> joint_node;       // node of each skeleton joint
  JointMap map;
  // The rig CanonicalToRig drives: the joints in the order of the hierarchy it follows (a
  // mapped joint under its canonical parent's joint), one frame of rest pose.
  BvhDocument rig;
  std::vector<int> rig_joint;  // skeleton joint of each rig joint
  std::vector<int> joint_rig;  // rig joint of each skeleton joint
  std::vector<std::string> reparented;
  double height = 0.0;

  // Feet on the ground: see StandOnFeet below.
  struct FeetReport {
    int contact_frames = 0;
    double before_mean = 0, before_worst = 0, after_mean = 0, after_worst = 0;
  };
  FeetReport StandOnFeet(const Motion& canonical, const Skeleton& rsk, Motion* rm) const;

  // One clip's animation appended to the document and its buffer.
  void AppendAnimation(json* doc, std::string* bin, const Motion& canonical,
                       const std::string& name, CharacterReport* report) const;
};

GltfCharacter::GltfCharacter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
GltfCharacter::GltfCharacter(GltfCharacter&&) noexcept = default;
GltfCharacter& GltfCharacter::operator=(GltfCharacter&&) noexcept = default;
GltfCharacter::~GltfCharacter() = default;

const std::string& GltfCharacter::path() const { return impl_->path; }
const Skeleton& GltfCharacter::skeleton() const { return impl_->skeleton; }
const std::vector<int>& GltfCharacter::nodes() const { return impl_->joint_node; }
const JointMap& GltfCharacter::map() const { return impl_->map; }

GltfCharacter GltfCharacter::Read(const std::string& path, const CharacterOptions& options) {
  auto impl = std::make_unique<Impl>();
  Impl& c = *impl;
  c.path = path;
  c.glb = ParseGlb(ReadFileToString(path), path);
  const json& doc = c.glb.doc;
  const auto fail = [&](const std::string& what) { throw Error(path + ": " + what); };

  const json& nodes = doc.contains("nodes") ? doc["nodes"] : json::array();
  if (!nodes.is_array()) fail("\"nodes\" is not an array");
  c.num_nodes = static_cast<int>(nodes.size());
  c.node_parent.assign(c.num_nodes, -1);
  c.node_rest.resize(c.num_nodes);
  for (int n = 0; n < c.num_nodes; ++n) {
    if (!nodes[n].is_object()) fail("nodes[" + std::to_string(n) + "] is not an object");
    c.node_rest[n] = NodeTrs(nodes[n], path, n);
    if (!nodes[n].contains("children")) continue;
    for (const auto& ch : nodes[n]["children"]) {
      if (!ch.is_number_integer() || ch.get<long long>() < 0 || ch.get<long long>() >= c.num_nodes)
        fail("nodes[" + std::to_string(n) + "].children names a node that does not exist");
      const int k = ch.get<int>();
      if (c.node_parent[k] >= 0 || k == n)
        fail("node " + std::to_string(k) + " has two parents (the node tree is not a tree)");
      c.node_parent[k] = n;
    }
  }
  // World rest transforms, parents first (a cycle is a node whose chain never ends).
  c.node_world.assign(c.num_nodes, Affine3d::Identity());
  std::vector<char> done(c.num_nodes, 0);
  for (int n = 0; n < c.num_nodes; ++n) {
    std::vector<int> chain;
    for (int k = n; k >= 0 && !done[k]; k = c.node_parent[k]) {
      chain.push_back(k);
      if (static_cast<int>(chain.size()) > c.num_nodes) fail("the node tree has a cycle");
    }
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      const int k = *it, p = c.node_parent[k];
      c.node_world[k] = (p >= 0 ? c.node_world[p] : Affine3d::Identity()) * Compose(c.node_rest[k]);
      done[k] = 1;
    }
  }

  // Joints: the union of the skins' joints.
  std::vector<char> is_joint(c.num_nodes, 0);
  if (!doc.contains("skins") || !doc["skins"].is_array() || doc["skins"].empty())
    fail("no skin: --onto animates a skinned character (a mesh bound to joints)");
  for (const auto& skin : doc["skins"]) {
    if (!skin.contains("joints") || !skin["joints"].is_array()) fail("a skin without joints");
    for (const auto& j : skin["joints"]) {
      if (!j.is_number_integer() || j.get<long long>() < 0 || j.get<long long>() >= c.num_nodes)
        fail("a skin names a joint node that does not exist");
      is_joint[j.get<int>()] = 1;
    }
  }
  // Parents before children: depth first from the roots, in node order.
  std::vector<std::vector<int>> kids(c.num_nodes);
  for (int n = 0; n < c.num_nodes; ++n)
    if (c.node_parent[n] >= 0) kids[c.node_parent[n]].push_back(n);
  c.node_joint.assign(c.num_nodes, -1);
  c.node_owner.assign(c.num_nodes, -1);
  std::set<std::string> names;
  std::vector<int> stack;
  for (int n = c.num_nodes - 1; n >= 0; --n)
    if (c.node_parent[n] < 0) stack.push_back(n);
  while (!stack.empty()) {
    const int n = stack.back();
    stack.pop_back();
    const int p = c.node_parent[n];
    const int owner_above = p >= 0 ? c.node_owner[p] : -1;
    if (is_joint[n]) {
      std::string name = nodes[n].value("name", std::string());
      if (name.empty()) name = "node " + std::to_string(n);
      if (names.count(name)) name += "#" + std::to_string(n);
      names.insert(name);
      const Vector3d pos = c.node_world[n].translation();
      const Vector3d offset =
          owner_above >= 0 ? Vector3d(pos - c.node_world[c.joint_node[owner_above]].translation())
                           : pos;
      c.node_joint[n] = c.skeleton.Add(name, owner_above, offset);
      c.joint_node.push_back(n);
      c.node_owner[n] = c.node_joint[n];
    } else {
      c.node_owner[n] = owner_above;
    }
    for (auto it = kids[n].rbegin(); it != kids[n].rend(); ++it) stack.push_back(*it);
  }
  const Skeleton& sk = c.skeleton;
  if (sk.num_joints() == 0) fail("its skins list no joints");
  {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (int n : c.joint_node) {
      lo = std::min(lo, c.node_world[n].translation().y());
      hi = std::max(hi, c.node_world[n].translation().y());
    }
    c.height = hi - lo;
  }

  // The map, and for a detected one, a body that stands.
  // The detector's advice names retarget's --map; a character's map is --onto-map.
  const auto located = [&](const SkeletonError& e) {
    std::string m = e.what();
    const std::string bvh_hint = "give a map file (--map)";
    const auto at = m.find(bvh_hint);
    if (at != std::string::npos)
      m.replace(at, bvh_hint.size(),
                "give the character a map file (--onto-map; samples/maps/ has examples)");
    return SkeletonError(e.joint(), path + ": " + m);
  };
  try {
    if (options.map.source.empty()) {
      c.map = DetectJointMap(sk);
    } else {
      c.map = options.map;
      CheckJointMap(c.map, sk);
    }
  } catch (const SkeletonError& e) {
    throw located(e);
  } catch (const UsageError&) {
    throw;
  } catch (const Error& e) {
    // A map file's names that are not the character's: list the ones it has.
    std::string names_list;
    for (const auto& n : sk.names) names_list += (names_list.empty() ? "" : ", ") + n;
    throw Error(path + ": " + e.what() + " (the character's joints: " + names_list + ")");
  }
  if (c.map.target != RetargetTarget::Mocap21)
    throw UsageError(path + ": --onto maps the character to mocap21; its map is for " +
                     std::string(RetargetTargetName(c.map.target)));
  const auto rig_of = [&](int canonical) {
    const std::string& s = c.map.source[canonical];
    return s.empty() ? -1 : sk.Find(s);
  };
  if (options.map.source.empty()) {
    const int hips = rig_of(0), head = rig_of(4) >= 0 ? rig_of(4) : rig_of(3);
    if (hips >= 0 && head >= 0) {
      const Vector3d up = c.node_world[c.joint_node[head]].translation() -
                          c.node_world[c.joint_node[hips]].translation();
      const double deg =
          up.norm() > 0 ? RadToDeg(std::acos(std::clamp(up.y() / up.norm(), -1.0, 1.0))) : 180.0;
      bool feet_below = true;
      for (int foot : {rig_of(15), rig_of(19)})
        if (foot >= 0 && c.node_world[c.joint_node[foot]].translation().y() >=
                             c.node_world[c.joint_node[hips]].translation().y())
          feet_below = false;
      if (deg > 45.0 || !feet_below) {
        std::ostringstream m;
        m << path << ": not a standing humanoid in its rest pose: from " << sk.names[hips] << " to "
          << sk.names[head] << " the body runs " << std::lround(deg)
          << " degrees from glTF's up axis (+Y)"
          << (feet_below ? "" : ", and its feet are not below its hips")
          << " (a quadruped, or a figure lying down?); a --map file maps it anyway";
        throw SkeletonError(hips, m.str());
      }
    }
  }

  // The hierarchy the motion follows: a mapped joint hangs from the joint of its canonical
  // parent when its glTF ancestors do not include that joint.
  const Skeleton canonical = Mocap21Skeleton();
  std::vector<int> logical = sk.parents;
  const auto is_ancestor = [&](int a, int j) {
    for (int k = logical[j]; k >= 0; k = logical[k])
      if (k == a) return true;
    return false;
  };
  for (int cj = 1; cj < canonical.num_joints(); ++cj) {
    const int r = rig_of(cj);
    if (r < 0) continue;
    int cp = canonical.parents[cj];
    while (cp >= 0 && rig_of(cp) < 0) cp = canonical.parents[cp];
    if (cp < 0) continue;
    const int rp = rig_of(cp);
    if (rp == r || is_ancestor(rp, r) || is_ancestor(r, rp)) continue;
    c.reparented.push_back(sk.names[r] + " follows " + sk.names[rp] + " (its glTF parent is " +
                           (sk.parents[r] >= 0 ? sk.names[sk.parents[r]] : "the scene") + ")");
    logical[r] = rp;
  }
  std::vector<std::vector<int>> lk(sk.num_joints());
  for (int j = 0; j < sk.num_joints(); ++j)
    if (logical[j] >= 0) lk[logical[j]].push_back(j);
  c.joint_rig.assign(sk.num_joints(), -1);
  const int hips = rig_of(0);
  for (int j = sk.num_joints() - 1; j >= 0; --j)
    if (logical[j] < 0) stack.push_back(j);
  while (!stack.empty()) {
    const int j = stack.back();
    stack.pop_back();
    BvhJoint bj;
    bj.name = sk.names[j];
    bj.parent = logical[j] >= 0 ? c.joint_rig[logical[j]] : -1;
    const Vector3d pos = c.node_world[c.joint_node[j]].translation();
    bj.offset = logical[j] >= 0
                    ? Vector3d(pos - c.node_world[c.joint_node[logical[j]]].translation())
                    : pos;
    if (bj.parent < 0 || j == hips)
      bj.channels = {Channel::Xposition, Channel::Yposition, Channel::Zposition};
    for (Channel r : {Channel::Zrotation, Channel::Xrotation, Channel::Yrotation})
      bj.channels.push_back(r);
    bj.first_channel = c.rig.num_channels;
    c.rig.num_channels += static_cast<int>(bj.channels.size());
    c.joint_rig[j] = static_cast<int>(c.rig.joints.size());
    c.rig_joint.push_back(j);
    c.rig.joints.push_back(std::move(bj));
    for (auto it = lk[j].rbegin(); it != lk[j].rend(); ++it) stack.push_back(*it);
  }
  c.rig.frame_time = 1.0 / 30.0;
  c.rig.num_frames = 1;
  c.rig.values.assign(c.rig.num_channels, 0.0);
  for (const auto& bj : c.rig.joints)
    if (bj.channels.size() == 6)
      for (int a = 0; a < 3; ++a) c.rig.values[bj.first_channel + a] = bj.offset[a];
  return GltfCharacter(std::move(impl));
}

namespace {

// Appends typed float data to `bin` (4-byte aligned), with its buffer view and accessor.
int AddAccessor(json* doc, std::string* bin, const std::vector<float>& data, const char* type,
                std::size_t count, bool min_max) {
  while (bin->size() % 4) bin->push_back('\0');
  const std::size_t offset = bin->size();
  bin->append(reinterpret_cast<const char*>(data.data()), data.size() * sizeof(float));
  (*doc)["bufferViews"].push_back(
      {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", data.size() * sizeof(float)}});
  json acc = {{"bufferView", (*doc)["bufferViews"].size() - 1},
              {"componentType", 5126},
              {"count", count},
              {"type", type}};
  if (min_max) {
    acc["min"] = json::array({*std::min_element(data.begin(), data.end())});
    acc["max"] = json::array({*std::max_element(data.begin(), data.end())});
  }
  (*doc)["accessors"].push_back(acc);
  return static_cast<int>((*doc)["accessors"].size()) - 1;
}

}  // namespace

// The character's feet on its ground on the canonical motion's contact frames. The rig follows
// the canonical bones' directions with its own bone lengths, so where its legs are proportioned
// otherwise, or its lowest foot joint is not a toe, a planted foot floats or sinks. On each frame
// where the canonical ankle or toe is in contact (ContactOptions' heights and speed), the lower
// of the rig's ankle and toe should be at its rest height (the character stands on its ground in
// its rest pose). The body is raised or lowered by the mean of what the planted feet are off,
// carried across the frames between contacts and smoothed over 5 frames; no bone turns, so every
// bone keeps the motion's direction. (Bending the legs by IK as well was tried: near a straight
// knee a centimetre costs up to 15 degrees of knee, and it could not lower a floating foot.)
GltfCharacter::Impl::FeetReport GltfCharacter::Impl::StandOnFeet(const Motion& canonical,
                                                                 const Skeleton& rsk,
                                                                 Motion* rm) const {
  FeetReport out;
  const int nf = rm->num_frames, nr = rsk.num_joints();
  const auto rig_of = [&](int cj) {
    const std::string& name = map.source[cj];
    const int j = name.empty() ? -1 : skeleton.Find(name);
    return j < 0 ? -1 : joint_rig[j];
  };
  struct Foot {
    int ankle, toe;      // rig joints (toe may be -1)
    int c_ankle, c_toe;  // canonical joints
  };
  std::vector<Foot> feet;
  for (const auto& [a, t] : {std::pair{mocap21::LeftFoot, mocap21::LeftToes},
                             std::pair{mocap21::RightFoot, mocap21::RightToes}})
    if (rig_of(a) >= 0) feet.push_back({rig_of(a), rig_of(t), a, t});
  const int hips = rig_of(mocap21::Hips);
  if (feet.empty() || hips < 0 || nf < 2) return out;

  // Contacts from the canonical motion (floor y = 0, metres).
  const WorldPose cw = ForwardKinematics(Mocap21Skeleton(), canonical);
  std::vector<std::vector<char>> planted;
  for (const auto& foot : feet)
    planted.push_back(detail::PlantedFrames(cw, canonical.frame_time, foot.c_ankle, foot.c_toe));

  const std::vector<Vector3d> rest = RestPositions(rsk);
  std::vector<Vector3d> pos(nr);
  std::vector<Quaterniond> rot(nr);
  const auto lift = [&](const Foot& foot) {
    double v = pos[foot.ankle].y() - rest[foot.ankle].y();
    if (foot.toe >= 0) v = std::min(v, pos[foot.toe].y() - rest[foot.toe].y());
    return v;
  };
  // Each frame's mean lift of the planted feet (and the figures before the change).
  std::vector<double> shift(nf, 0.0);
  std::vector<char> known(nf, 0);
  std::vector<std::vector<double>> lifts(feet.size(), std::vector<double>(nf, 0.0));
  double sum = 0;
  // The hips' parent's world rotation each frame: moving the hips does not turn it.
  const int hp = rsk.parents[hips];
  std::vector<Quaterniond> parent(nf, Quaterniond::Identity());
  for (int f = 0; f < nf; ++f) {
    ForwardKinematicsFrame(rsk, *rm, f, pos.data(), rot.data());
    if (hp >= 0) parent[f] = rot[hp];
    int n = 0;
    for (std::size_t k = 0; k < feet.size(); ++k) {
      lifts[k][f] = lift(feet[k]);
      if (!planted[k][f]) continue;
      shift[f] += lifts[k][f];
      ++n;
      ++out.contact_frames;
      sum += std::abs(lifts[k][f]);
      out.before_worst = std::max(out.before_worst, std::abs(lifts[k][f]));
    }
    if (n) {
      shift[f] /= n;
      known[f] = 1;
    }
  }
  if (out.contact_frames == 0) return out;
  out.before_mean = sum / out.contact_frames;
  // Between contacts the shift goes linearly from one planted frame's to the next's (held at the
  // ends), then a 5-frame moving mean takes the steps out.
  const std::vector<double> smooth = detail::CarryAndSmooth(shift, known);
  sum = 0;
  for (int f = 0; f < nf; ++f) {
    rm->translation(f, hips) -= parent[f].conjugate() * Vector3d(0, smooth[f], 0);
    for (std::size_t k = 0; k < feet.size(); ++k)
      if (planted[k][f]) {
        const double e = std::abs(lifts[k][f] - smooth[f]);
        sum += e;
        out.after_worst = std::max(out.after_worst, e);
      }
  }
  out.after_mean = sum / out.contact_frames;
  return out;
}

void GltfCharacter::Impl::AppendAnimation(json* doc_out, std::string* bin, const Motion& canonical,
                                          const std::string& name, CharacterReport* report) const {
  json& doc = *doc_out;
  const Impl& c = *this;
  if (canonical.num_joints != mocap21::kCount)
    throw Error("--onto: the motion has " + std::to_string(canonical.num_joints) +
                " joints; it must be a mocap21 motion (" + std::to_string(mocap21::kCount) + ")");
  if (canonical.num_frames <= 0) throw Error("--onto: the motion has no frames");
  canonical.Validate();
  RigOptions ro;
  ro.map = c.map;
  ro.level_feet = false;  // StandOnFeet below puts the feet at the character's rest heights
  RigReport rr;
  BvhDocument moved;
  try {
    moved = CanonicalToRig(canonical, c.rig, ro, &rr);
  } catch (const SkeletonError& e) {
    throw SkeletonError(e.joint(), c.path + ": " + e.what());
  }
  Skeleton rsk;
  Motion rm;
  ToSkeletonMotion(moved, &rsk, &rm);
  const FeetReport feet = StandOnFeet(canonical, rsk, &rm);
  const WorldPose pose = ForwardKinematics(rsk, rm);
  const int nf = rm.num_frames, nj = c.skeleton.num_joints();

  // Each frame: the rigid world change of every joint, then each joint's local transform.
  std::vector<Quaterniond> rot(static_cast<std::size_t>(nf) * nj);
  std::vector<Vector3d> tra(static_cast<std::size_t>(nf) * nj);
  std::vector<char> moves(nj, 0);
  const double tol = 1e-7 * std::max(c.height, 1e-6);
  std::vector<Affine3d> delta(nj);
  for (int f = 0; f < nf; ++f) {
    for (int j = 0; j < nj; ++j) {
      const int r = c.joint_rig[j];
      const Quaterniond g = pose.rotations[static_cast<std::size_t>(f) * rsk.num_joints() + r];
      const Vector3d p = pose.position(f, r);
      const Vector3d rest = c.node_world[c.joint_node[j]].translation();
      Affine3d d = Affine3d::Identity();
      d.translate(p - g * rest);
      d.rotate(g);
      delta[j] = d;
    }
    for (int j = 0; j < nj; ++j) {
      const int n = c.joint_node[j], pn = c.node_parent[n];
      Affine3d parent = Affine3d::Identity();
      if (pn >= 0)
        parent = (c.node_owner[pn] >= 0 ? delta[c.node_owner[pn]] : Affine3d::Identity()) *
                 c.node_world[pn];
      const Affine3d local = parent.inverse() * delta[j] * c.node_world[n];
      const std::size_t i = static_cast<std::size_t>(f) * nj + j;
      Quaterniond q = RotationOf(local.linear(), c.node_rest[n].s);
      if (f > 0 && q.dot(rot[i - nj]) < 0) q.coeffs() = -q.coeffs();
      rot[i] = q;
      tra[i] = local.translation();
      if ((tra[i] - c.node_rest[n].t).norm() > tol) moves[j] = 1;
    }
  }

  std::vector<float> times(nf);
  for (int f = 0; f < nf; ++f) times[f] = static_cast<float>(f * canonical.frame_time);
  const int input = AddAccessor(&doc, bin, times, "SCALAR", nf, true);
  json samplers = json::array(), channels = json::array();
  const auto channel = [&](int accessor, int node, const char* what) {
    samplers.push_back({{"input", input}, {"output", accessor}, {"interpolation", "LINEAR"}});
    channels.push_back(
        {{"sampler", samplers.size() - 1}, {"target", {{"node", node}, {"path", what}}}});
  };
  for (int j = 0; j < nj; ++j) {
    const int n = c.joint_node[j];
    std::vector<float> q(static_cast<std::size_t>(nf) * 4);
    for (int f = 0; f < nf; ++f) {
      const Quaterniond& r = rot[static_cast<std::size_t>(f) * nj + j];
      const Eigen::Vector4f v = r.coeffs().cast<float>().normalized();
      for (int a = 0; a < 4; ++a) q[f * 4 + a] = v[a];
    }
    channel(AddAccessor(&doc, bin, q, "VEC4", nf, false), n, "rotation");
    if (moves[j]) {
      std::vector<float> t(static_cast<std::size_t>(nf) * 3);
      for (int f = 0; f < nf; ++f)
        for (int a = 0; a < 3; ++a)
          t[f * 3 + a] = static_cast<float>(tra[static_cast<std::size_t>(f) * nj + j][a]);
      channel(AddAccessor(&doc, bin, t, "VEC3", nf, false), n, "translation");
    }
    if (c.node_rest[n].from_matrix) {
      // glTF animates translation, rotation and scale, never a matrix.
      json& node = doc["nodes"][n];
      const Trs& trs = c.node_rest[n];
      node.erase("matrix");
      node["translation"] = {trs.t.x(), trs.t.y(), trs.t.z()};
      node["rotation"] = {trs.r.x(), trs.r.y(), trs.r.z(), trs.r.w()};
      node["scale"] = {trs.s.x(), trs.s.y(), trs.s.z()};
    }
  }
  std::set<std::string> taken;
  for (const auto& a : doc["animations"])
    if (a.contains("name") && a["name"].is_string()) taken.insert(a["name"].get<std::string>());
  const std::string base = name.empty() ? "mocap" : name;
  std::string unique = base;
  for (int k = 2; taken.count(unique); ++k) unique = base + " " + std::to_string(k);
  doc["animations"].push_back({{"name", unique}, {"samplers", samplers}, {"channels", channels}});

  if (report) {
    *report = CharacterReport();
    report->preset = rr.preset;
    report->alignment = rr.alignment;
    report->root_scale = rr.root_scale;
    report->root_carrier = rr.root_carrier;
    report->driven = rr.driven;
    report->kept = rr.kept;
    report->reparented = c.reparented;
    report->animation = unique;
    report->animation_index = static_cast<int>(doc["animations"].size()) - 1;
    report->frames = nf;
    report->channels = static_cast<int>(channels.size());
    report->height = c.height;
    report->units_to_metres = 1.0;
    report->contact_frames = feet.contact_frames;
    report->foot_lift_before_mean = feet.before_mean;
    report->foot_lift_before_worst = feet.before_worst;
    report->foot_lift_mean = feet.after_mean;
    report->foot_lift_worst = feet.after_worst;
  }
}

std::string GltfCharacter::Animate(const std::vector<GltfClip>& clips,
                                   std::vector<CharacterReport>* reports) const {
  const Impl& c = *impl_;
  if (clips.empty()) throw UsageError("--onto: no motion to put on the character");
  json doc = c.glb.doc;
  std::string bin = c.glb.bin;
  if (!c.glb.has_bin) {
    if (doc.contains("buffers") && !doc["buffers"].empty() && doc["buffers"][0].contains("uri"))
      throw Error(c.path +
                  ": its first buffer is an external file and it has no binary chunk; --onto "
                  "appends the animation to the .glb's own buffer");
    if (!doc.contains("buffers") || doc["buffers"].empty())
      doc["buffers"] = json::array({json::object()});
  } else {
    if (!doc.contains("buffers") || doc["buffers"].empty() || doc["buffers"][0].contains("uri"))
      throw Error(c.path + ": its binary chunk has no buffer that refers to it");
    const std::size_t declared = doc["buffers"][0].value("byteLength", std::size_t{0});
    if (declared > bin.size())
      throw Error(c.path + ": buffers[0].byteLength (" + std::to_string(declared) +
                  ") is longer than its binary chunk (" + std::to_string(bin.size()) + ")");
  }
  for (const char* key : {"bufferViews", "accessors", "animations"})
    if (!doc.contains(key)) doc[key] = json::array();
  if (reports) reports->assign(clips.size(), CharacterReport());
  for (std::size_t i = 0; i < clips.size(); ++i)
    c.AppendAnimation(&doc, &bin, clips[i].motion, clips[i].name,
                      reports ? &(*reports)[i] : nullptr);
  doc["buffers"][0]["byteLength"] = bin.size();

  return detail::AssembleGlb(doc.dump(), bin.data(), bin.size());
}

void GltfCharacter::AnimateToFile(const std::vector<GltfClip>& clips, const std::string& path,
                                  std::vector<CharacterReport>* reports) const {
  if (LowerExtension(path) != ".glb")
    throw UsageError("--onto writes a binary glTF: the output must end in .glb, not " + path);
  WriteFileAtomic(path, Animate(clips, reports));
}

}  // namespace mocap
