#include "mocap/viewer.h"

#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "mocap/bvh.h"
#include "mocap/error.h"
#include "mocap/gltf.h"
#include "mocap/io.h"
#include "mocap/scene.h"
#include "viewer_page.h"

#ifndef MOCAP_THREE_DIR_DEFAULT
#define MOCAP_THREE_DIR_DEFAULT ""
#endif

namespace mocap {
namespace fs = std::filesystem;
namespace {

bool HasThree(const fs::path& dir) {
  std::error_code ec;
  return !dir.empty() && fs::is_regular_file(dir / "build" / "three.module.min.js", ec);
}

// The ES modules the page imports, by the specifier its import map gives each, and the
// relative imports inside them rewritten to those specifiers (a data: URL has no base to
// resolve "./x.js" against).
struct ThreeModule {
  const char* specifier;
  const char* path;
};
constexpr ThreeModule kModules[] = {
    {"three-core", "build/three.core.min.js"},
    {"three", "build/three.module.min.js"},
    {"three/addons/utils/BufferGeometryUtils.js", "examples/jsm/utils/BufferGeometryUtils.js"},
    {"three/addons/loaders/GLTFLoader.js", "examples/jsm/loaders/GLTFLoader.js"},
    {"three/addons/controls/OrbitControls.js", "examples/jsm/controls/OrbitControls.js"},
};
constexpr const char* kRewrites[][2] = {
    {"\"./three.core.min.js\"", "\"three-core\""},
    {"'./three.core.min.js'", "'three-core'"},
    {"'../utils/BufferGeometryUtils.js'", "'three/addons/utils/BufferGeometryUtils.js'"},
};

void ReplaceAll(std::string* s, const std::string& from, const std::string& to) {
  for (std::size_t at = s->find(from); at != std::string::npos; at = s->find(from, at + to.size()))
    s->replace(at, from.size(), to);
}

// A relative import left after the rewrites: a three.js whose files import others we do not
// inline. Returns the offending text, or "".
std::string RelativeImport(const std::string& js) {
  for (const char* from : {"from\"./", "from\"../", "from './", "from '../", "from \"./",
                           "from \"../", "import\"./", "import './", "import(\"./", "import('./"}) {
    const std::size_t at = js.find(from);
    if (at != std::string::npos) return js.substr(at, std::min<std::size_t>(60, js.size() - at));
  }
  return "";
}

// JSON text safe inside a <script> element: no "</script>" or "<!--" can appear.
std::string ScriptSafe(const std::string& json) {
  std::string out;
  out.reserve(json.size());
  for (char c : json) {
    if (c == '<')
      out += "\\u003c";
    else
      out += c;
  }
  return out;
}

std::string HtmlText(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '@':
        out += "&#64;";
        break;  // never a marker of the page
      default:
        out += c;
    }
  }
  return out;
}

bool IsRelativeUri(const std::string& uri) {
  if (uri.empty() || uri.rfind("data:", 0) == 0) return false;
  const std::size_t colon = uri.find(':'), slash = uri.find('/');
  const bool has_scheme =
      colon != std::string::npos && (slash == std::string::npos || colon < slash);
  return !has_scheme && uri[0] != '/';
}

std::string UriDecode(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
      out += static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

std::string MimeOf(const std::string& uri, const char* fallback) {
  const std::string ext = fs::path(uri).extension().string();
  if (ext == ".png") return "image/png";
  if (ext == ".jpg" || ext == ".jpeg") return "image/jpeg";
  if (ext == ".webp") return "image/webp";
  return fallback;
}

// Line and column (1-based) of byte `at` in `text`.
std::pair<std::size_t, std::size_t> LineColumn(const std::string& text, std::size_t at) {
  std::size_t line = 1, col = 1;
  for (std::size_t i = 0; i < at && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return {line, col};
}

}  // namespace

std::string Base64(const std::string& bytes) {
  static const char* kDigits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
  for (; i + 3 <= bytes.size(); i += 3) {
    const unsigned v = b[i] << 16 | b[i + 1] << 8 | b[i + 2];
    out += kDigits[v >> 18];
    out += kDigits[(v >> 12) & 63];
    out += kDigits[(v >> 6) & 63];
    out += kDigits[v & 63];
  }
  if (i + 1 == bytes.size()) {
    const unsigned v = b[i] << 16;
    out += kDigits[v >> 18];
    out += kDigits[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == bytes.size()) {
    const unsigned v = b[i] << 16 | b[i + 1] << 8;
    out += kDigits[v >> 18];
    out += kDigits[(v >> 12) & 63];
    out += kDigits[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

std::string FindThreeJs(const std::string& hint) {
  std::vector<fs::path> tried;
  auto ok = [&](const fs::path& p) {
    tried.push_back(p);
    return HasThree(p);
  };
  if (!hint.empty()) {
    if (ok(hint)) return hint;
    throw IoError(hint + ": not three.js's package folder (no build/three.module.min.js)");
  }
  if (const char* env = std::getenv("MOCAP_THREE_DIR"); env && *env) {
    if (ok(env)) return env;
    throw IoError(std::string("MOCAP_THREE_DIR=") + env +
                  ": not three.js's package folder (no build/three.module.min.js)");
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec && ok(exe.parent_path().parent_path() / "share" / "mocap" / "three"))
    return tried.back().string();
  if (ok(MOCAP_THREE_DIR_DEFAULT)) return tried.back().string();
  std::string where;
  for (const auto& p : tried)
    if (!p.empty()) where += (where.empty() ? "" : ", ") + p.string();
  throw IoError("three.js not found (looked in " + where +
                "): run scripts/deps.sh, which installs it with npm in tools/, or give --three "
                "DIR (or MOCAP_THREE_DIR) for a three.js package folder");
}

std::string ThreeJsVersion(const std::string& three_dir) {
  try {
    const auto doc =
        nlohmann::json::parse(ReadFileToString((fs::path(three_dir) / "package.json").string()));
    return doc.value("version", "");
  } catch (const std::exception&) {
    return "";
  }
}

ViewClip ReadViewClip(const std::string& path, const std::string& label, double units_to_metres) {
  const std::string ext = LowerExtension(path);
  if (ext == ".bvh") {
    BvhReadOptions ro;
    ro.require_frames = true;
    Skeleton sk;
    Motion m;
    ToSkeletonMotion(ReadMotionFile(path, ro), &sk, &m);
    return ViewClipFromMotion(sk, m, label, units_to_metres);
  }
  if (ext != ".glb" && ext != ".gltf")
    throw UsageError(path + ": the viewer reads .bvh, .glb and .gltf files (by extension)");
  ViewClip clip;
  clip.label = label;
  std::string bytes = ReadFileToString(path);
  if (bytes.size() >= 12 && bytes.compare(0, 4, "glTF") == 0) {
    clip.bytes = std::move(bytes);
    return clip;
  }
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(bytes);
  } catch (const nlohmann::json::parse_error& e) {
    const auto [line, col] = LineColumn(bytes, e.byte > 0 ? e.byte - 1 : 0);
    throw ParseError(path, line, col,
                     "neither a GLB (no 'glTF' header) nor glTF JSON (it does not parse)");
  }
  if (!doc.is_object() || !doc.contains("asset"))
    throw ParseError(path, 1, 1, "not a glTF document: no \"asset\" object");
  const fs::path dir = fs::path(path).parent_path();
  for (const char* list : {"buffers", "images"}) {
    if (!doc.contains(list) || !doc[list].is_array()) continue;
    for (auto& item : doc[list]) {
      if (!item.is_object() || !item.contains("uri") || !item["uri"].is_string()) continue;
      const std::string uri = item["uri"];
      if (!IsRelativeUri(uri)) continue;
      const std::string data = ReadFileToString((dir / UriDecode(uri)).string());
      item["uri"] = "data:" + MimeOf(uri, "application/octet-stream") + ";base64," + Base64(data);
    }
  }
  clip.bytes = doc.dump();
  return clip;
}

ViewClip ViewClipFromMotion(const Skeleton& skeleton, const Motion& motion,
                            const std::string& label, double units_to_metres) {
  GltfOptions go;
  go.units_to_metres = units_to_metres > 0 ? units_to_metres : GuessUnitsToMetres(skeleton);
  ViewClip clip;
  clip.label = label;
  clip.bytes = ExportGltfString(skeleton, {GltfClip{label, motion}}, go, true);
  return clip;
}

std::string ViewerPage(const std::vector<ViewClip>& clips, const ViewerOptions& options) {
  if (clips.empty()) throw UsageError("the viewer needs at least one clip");
  const std::string dir = FindThreeJs(options.three_dir);
  nlohmann::ordered_json imports;
  for (const auto& m : kModules) {
    const std::string file = (fs::path(dir) / m.path).string();
    std::string js = ReadFileToString(file);
    for (const auto& r : kRewrites) ReplaceAll(&js, r[0], r[1]);
    if (const std::string rel = RelativeImport(js); !rel.empty())
      throw IoError(file + ": imports a module the viewer does not inline (" + rel +
                    "...); three.js " + ThreeJsVersion(dir) +
                    " has another layout than 0.171, the version tools/package.json names");
    imports[m.specifier] = "data:text/javascript;base64," + Base64(js);
  }
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const auto& c : clips) list.push_back({{"label", c.label}, {"data", Base64(c.bytes)}});
  const std::string title = options.title.empty() ? "mocap view" : options.title;
  std::string page = kViewerPage;
  ReplaceAll(&page, "@TITLE@", HtmlText(title));
  ReplaceAll(&page, "@IMPORTMAP@", ScriptSafe(nlohmann::ordered_json{{"imports", imports}}.dump()));
  // Last: the clips' text is never searched for the other markers.
  const std::size_t at = page.find("@CLIPS@");
  page.replace(at, 7, ScriptSafe(list.dump()));
  return page;
}

}  // namespace mocap
