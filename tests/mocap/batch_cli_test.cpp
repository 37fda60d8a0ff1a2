// Batch mode (issue 17): convert, resample, mirror, retarget and render take many inputs and an
// output folder or a {stem} pattern, write each file exactly as the single-file command does,
// the same bytes for any --threads, go on past a bad file and exit 1 with a summary.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mocap/io.h"
#include "support/test_support.h"

namespace {

namespace fs = std::filesystem;

struct Inputs {
  std::string dir;
  std::vector<std::string> clips;  // good clips
  std::string bad;                 // a file that is not BVH
  std::string Args(bool with_bad) const {
    std::string s;
    for (std::size_t i = 0; i < clips.size(); ++i) {
      s += " " + clips[i];
      if (with_bad && i == 1) s += " " + bad;  // in the middle, so the later ones must still run
    }
    return s;
  }
};

// Four synthetic clips (the project's own generator), and a corpus file from another exporter
// when the shared data is there.
Inputs MakeInputs(const std::string& name) {
  Inputs in;
  in.dir = mocap_test::TempDir(name);
  const std::string m = mocap_test::MocapBinary();
  std::string out;
  EXPECT_EQ(mocap_test::Run(m + " synth -o " + in.dir + "/clips --takes 1 --contents walk wave " +
                                "--styles sad proud -q",
                            &out),
            0)
      << out;
  for (const auto& e : fs::directory_iterator(in.dir + "/clips"))
    in.clips.push_back(e.path().string());
  std::sort(in.clips.begin(), in.clips.end());
  const std::string cmu = mocap_test::CorpusDir() + "/assimp/01_01.bvh";
  if (!mocap_test::CorpusDir().empty() && fs::exists(cmu)) in.clips.push_back(cmu);
  in.bad = in.dir + "/broken.bvh";
  mocap::WriteFileAtomic(in.bad, "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 zero\n");
  return in;
}

std::string Stem(const std::string& path) { return fs::path(path).stem().string(); }

TEST(BatchCli, EachFileAsTheSingleCommandWritesItAndTheSameForAnyThreads) {
  const Inputs in = MakeInputs("batch-cli");
  ASSERT_GE(in.clips.size(), 4u);
  const std::string m = mocap_test::MocapBinary();
  struct Case {
    std::string name, single, batch, ext;  // single: "IN" and "OUT"; batch: the options
  };
  const std::vector<Case> cases = {
      {"convert-glb", "convert IN -o OUT", "convert ARGS -o '" + in.dir + "/DEST/{stem}.glb'",
       ".glb"},
      {"convert-bvh", "convert IN OUT --order ZYX", "convert ARGS " + in.dir + "/DEST/ --order ZYX",
       ".bvh"},
      {"resample", "resample IN -o OUT --fps 24", "resample ARGS -o " + in.dir + "/DEST/ --fps 24",
       ".bvh"},
      {"mirror", "mirror IN -o OUT", "mirror ARGS -o '" + in.dir + "/DEST/{stem}.bvh'", ".bvh"},
      {"retarget", "retarget IN OUT -q", "retarget ARGS -o " + in.dir + "/DEST/", ".bvh"},
      {"render", "render IN -o OUT --figures 4", "render ARGS -o " + in.dir + "/DEST/ --figures 4",
       ".png"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    // The single-file command, one process per file: the truth the batch must match.
    const std::string single_dir = in.dir + "/" + c.name + "-single";
    fs::create_directories(single_dir);
    std::string out;
    for (const auto& clip : in.clips) {
      std::string cmd = c.single;
      cmd.replace(cmd.find("IN"), 2, clip);
      cmd.replace(cmd.find("OUT"), 3, single_dir + "/" + Stem(clip) + c.ext);
      ASSERT_EQ(mocap_test::Run(m + " " + cmd, &out), 0) << cmd << "\n" << out;
    }
    for (const int threads : {1, 2}) {
      const std::string dest = c.name + "-t" + std::to_string(threads);
      std::string cmd = c.batch;
      cmd.replace(cmd.find("ARGS"), 4, in.Args(true));
      cmd.replace(cmd.find("DEST"), 4, dest);
      cmd += " --threads " + std::to_string(threads) + " --json";
      std::string json;
      // A bad file fails alone: exit 1, the others written, the failure located.
      EXPECT_EQ(mocap_test::Run(m + " " + cmd + " 2> " + in.dir + "/err.txt", &json, false), 1)
          << cmd;
      const std::string err = mocap::ReadFileToString(in.dir + "/err.txt");
      EXPECT_NE(err.find("broken.bvh:4:"), std::string::npos) << err;
      EXPECT_NE(err.find("wrote " + std::to_string(in.clips.size()) + " of " +
                         std::to_string(in.clips.size() + 1) + " files, 1 failed"),
                std::string::npos)
          << err;
      const auto j = nlohmann::json::parse(json);
      EXPECT_EQ(j.at("written"), in.clips.size());
      EXPECT_EQ(j.at("failed"), 1);
      ASSERT_EQ(j.at("files").size(), in.clips.size() + 1);
      EXPECT_TRUE(j["files"][2].contains("error")) << j["files"][2];  // in the order given
      EXPECT_FALSE(fs::exists(in.dir + "/" + dest + "/broken" + c.ext));
      for (const auto& clip : in.clips) {
        const std::string a = single_dir + "/" + Stem(clip) + c.ext;
        const std::string b = in.dir + "/" + dest + "/" + Stem(clip) + c.ext;
        ASSERT_TRUE(fs::exists(b)) << b;
        EXPECT_TRUE(mocap::ReadFileToString(a) == mocap::ReadFileToString(b)) << a << " vs " << b;
      }
    }
  }
}

TEST(BatchCli, RefusesPlansThatWouldLoseOrOverwriteFiles) {
  const Inputs in = MakeInputs("batch-cli-plan");
  const std::string m = mocap_test::MocapBinary();
  std::string out;
  const std::string& a = in.clips[0];
  // Two inputs with the same name would write one file.
  fs::create_directories(in.dir + "/other");
  fs::copy_file(a, in.dir + "/other/" + fs::path(a).filename().string());
  EXPECT_EQ(mocap_test::Run(m + " mirror " + a + " " + in.dir + "/other/" +
                                fs::path(a).filename().string() + " -o " + in.dir + "/same/",
                            &out),
            2);
  EXPECT_NE(out.find("would both write"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(in.dir + "/same"));
  // An output onto its own input.
  EXPECT_EQ(mocap_test::Run(m + " resample " + a + " " + in.clips[1] + " -o '" +
                                fs::path(a).parent_path().string() + "/{stem}.bvh' --fps 10",
                            &out),
            2);
  EXPECT_NE(out.find("would overwrite the input"), std::string::npos) << out;
  // ... spelled another way, and through a link to its folder.
  const std::string folder = fs::path(a).parent_path().string();
  const std::string dotted = folder + "/./" + fs::path(folder).filename().string() + "/../";
  fs::create_directory_symlink(folder, in.dir + "/link");
  for (const std::string& to : {folder + "/sub/../", dotted, in.dir + "/link/"}) {
    EXPECT_EQ(
        mocap_test::Run(
            m + " resample " + a + " " + in.clips[1] + " -o '" + to + "{stem}.bvh' --fps 10", &out),
        2)
        << to;
    EXPECT_NE(out.find("would overwrite the input"), std::string::npos) << to << ": " << out;
  }
  // Several inputs to one BVH file: a usage error that names the ways to write them.
  EXPECT_EQ(
      mocap_test::Run(m + " mirror " + a + " " + in.clips[1] + " -o " + in.dir + "/x.bvh", &out),
      2);
  EXPECT_NE(out.find("output folder"), std::string::npos) << out;
  // A pattern of a format the command does not write.
  EXPECT_EQ(
      mocap_test::Run(m + " resample " + a + " -o '" + in.dir + "/{stem}.txt' --fps 10", &out), 2);
  EXPECT_NE(out.find("unknown extension .txt"), std::string::npos) << out;
  // A folder, even for one input, is a batch of one.
  fs::create_directories(in.dir + "/one");
  EXPECT_EQ(mocap_test::Run(m + " mirror " + a + " -o " + in.dir + "/one -q", &out), 0) << out;
  EXPECT_TRUE(fs::exists(in.dir + "/one/" + Stem(a) + ".bvh"));
}

}  // namespace
