#include "support/test_support.h"

#include <sys/stat.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "mocap/io.h"

namespace fs = std::filesystem;

namespace mocap_test {

static std::string EnvOr(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return (v && *v) ? std::string(v) : std::string(fallback);
}

static std::string IfDir(const std::string& p) {
  std::error_code ec;
  return fs::is_directory(p, ec) ? p : std::string();
}

static std::vector<std::string> BvhUnder(const std::string& dir) {
  std::vector<std::string> out;
  if (dir.empty()) return out;
  for (auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".bvh") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

std::string SharedDataDir() { return IfDir(EnvOr("MOCAP_SHARED_DATA", MOCAP_SHARED_DATA_DIR)); }
std::string CorpusDir() {
  const std::string d = SharedDataDir();
  return d.empty() ? d : IfDir(d + "/corpus");
}
std::vector<std::string> CorpusFiles() { return BvhUnder(CorpusDir()); }
std::string BandaiDir() { return IfDir(EnvOr("MOCAP_BANDAI_DIR", MOCAP_BANDAI_DIR)); }
std::vector<std::string> BandaiFiles() { return BvhUnder(BandaiDir()); }
std::string SourceDir() { return MOCAP_SOURCE_DIR; }
std::string BinaryDir() { return MOCAP_BINARY_DIR; }
std::string MocapBinary() { return BinaryDir() + "/bin/mocap"; }

std::string TempDir(const std::string& name) {
  std::random_device rd;
  const fs::path p = fs::path(BinaryDir()) / "test-tmp" / (name + "-" + std::to_string(rd()));
  fs::create_directories(p);
  return p.string();
}

int Run(const std::string& command, std::string* output, bool merge_stderr) {
  const std::string cmd = command + (merge_stderr ? " 2>&1" : "");
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) return -1;
  std::array<char, 4096> buf{};
  std::string out;
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
  const int status = ::pclose(pipe);
  if (output) *output = out;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

::testing::AssertionResult QuatNear(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b,
                                    double tol) {
  const double d = std::min(1.0, std::abs(a.normalized().dot(b.normalized())));
  const double angle = 2.0 * std::acos(d);
  if (angle <= tol) return ::testing::AssertionSuccess();
  std::ostringstream s;
  s << "rotations differ by " << angle << " rad (tol " << tol << "): (" << a.coeffs().transpose()
    << ") vs (" << b.coeffs().transpose() << ")";
  return ::testing::AssertionFailure() << s.str();
}

::testing::AssertionResult VecNear(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double tol) {
  const double d = (a - b).norm();
  if (d <= tol) return ::testing::AssertionSuccess();
  std::ostringstream s;
  s << "vectors differ by " << d << " (tol " << tol << "): (" << a.transpose() << ") vs ("
    << b.transpose() << ")";
  return ::testing::AssertionFailure() << s.str();
}

std::string WriteFakeThreeJs(const std::string& dir, const std::string& loader_import) {
  fs::create_directories(dir + "/build");
  fs::create_directories(dir + "/examples/jsm/utils");
  fs::create_directories(dir + "/examples/jsm/loaders");
  fs::create_directories(dir + "/examples/jsm/controls");
  mocap::WriteFileAtomic(dir + "/package.json", R"({"name": "three", "version": "0.171.0"})");
  mocap::WriteFileAtomic(dir + "/build/three.core.min.js", "export const Core=1;");
  mocap::WriteFileAtomic(dir + "/build/three.module.min.js",
                         "import{Core as e}from\"./three.core.min.js\";export{Core}from\"./three."
                         "core.min.js\";");
  mocap::WriteFileAtomic(dir + "/examples/jsm/utils/BufferGeometryUtils.js",
                         "import { Core } from 'three';\nexport const U = 1;\n");
  mocap::WriteFileAtomic(dir + "/examples/jsm/loaders/GLTFLoader.js",
                         "import { Core } from 'three';\nimport { U } from " + loader_import +
                             ";\nexport class GLTFLoader {}\n");
  mocap::WriteFileAtomic(dir + "/examples/jsm/controls/OrbitControls.js",
                         "import { Core } from 'three';\nexport class OrbitControls {}\n");
  return dir;
}

std::string Unbase64(const std::string& text) {
  const std::string digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  unsigned v = 0;
  int bits = 0;
  for (char c : text) {
    if (c == '=') break;
    v = v << 6 | static_cast<unsigned>(digits.find(c));
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += static_cast<char>((v >> bits) & 0xff);
    }
  }
  return out;
}

std::vector<std::pair<std::string, std::string>> ViewerPageClips(const std::string& page) {
  const std::string open = "<script type=\"application/json\" id=\"mocap-clips\">";
  const std::size_t a = page.find(open);
  if (a == std::string::npos) return {};
  const std::size_t from = a + open.size();
  const auto list = nlohmann::json::parse(page.substr(from, page.find("</script>", from) - from));
  std::vector<std::pair<std::string, std::string>> clips;
  for (const auto& c : list) clips.emplace_back(c.at("label"), Unbase64(c.at("data")));
  return clips;
}

}  // namespace mocap_test
