// Shared helpers for the test suites: where the real data is, matchers for rotations and
// positions, and temporary folders.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace mocap_test {

// ../shared/data (override: MOCAP_SHARED_DATA); empty string when the folder is absent.
std::string SharedDataDir();
// ../shared/data/corpus, or empty.
std::string CorpusDir();
// Every .bvh under the corpus, sorted; empty when absent.
std::vector<std::string> CorpusFiles();
// The unpacked Bandai-Namco clips (override: MOCAP_BANDAI_DIR; scripts/unpack-data.sh makes
// them); empty when absent.
std::string BandaiDir();
std::vector<std::string> BandaiFiles();
// The project's source and build folders (for the CLI binary: BinaryDir() + "/bin/mocap").
std::string SourceDir();
std::string BinaryDir();
std::string MocapBinary();
// A fresh empty folder under the build tree, removed by nothing (inspect after a failure).
std::string TempDir(const std::string& name);
// Runs a shell command, returns its exit status and captures stdout (+ stderr if asked).
int Run(const std::string& command, std::string* output = nullptr, bool merge_stderr = true);

// A made-up three.js package under `dir` with the five files the viewer page inlines
// (mocap/viewer.h), each importing the others as three.js 0.171 does, GLTFLoader its
// BufferGeometryUtils by `loader_import` (a quoted specifier). Returns `dir`.
std::string WriteFakeThreeJs(
    const std::string& dir, const std::string& loader_import = "'../utils/BufferGeometryUtils.js'");
// The viewer page's clips: its JSON list of {label, data}, with data decoded from base64.
std::vector<std::pair<std::string, std::string>> ViewerPageClips(const std::string& page);
// Standard base64 decoding.
std::string Unbase64(const std::string& text);

// Skips the current test with a clear message when `path` is empty.
#define MOCAP_REQUIRE_DATA(path, what)                                                      \
  do {                                                                                      \
    if ((path).empty()) GTEST_SKIP() << what << " not found; see ../shared/data/README.md"; \
  } while (0)

// Rotation equality up to sign: angle between the two rotations below tol (radians).
::testing::AssertionResult QuatNear(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b,
                                    double tol);
::testing::AssertionResult VecNear(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double tol);

}  // namespace mocap_test

#define EXPECT_QUAT_NEAR(a, b, tol) EXPECT_TRUE(::mocap_test::QuatNear((a), (b), (tol)))
#define EXPECT_VEC_NEAR(a, b, tol) EXPECT_TRUE(::mocap_test::VecNear((a), (b), (tol)))
