// Data-parallel training over c10d/Gloo (issue 8): two ranks on 127.0.0.1, run as two threads of
// this process (each with its own process group, exactly as two processes would connect).
// Truth: a single-process run on the whole batch, trained by the same code without any
// collective. Gradient averaging, sliced noise and the split validation must reproduce it up to
// float rounding, and the ranks must end bit-identical. No torch in this file.
#include <gtest/gtest.h>

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <future>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "mocap/error.h"
#include "style/model.h"
#include "style/trainer.h"
#include "support/sinusoid_windows.h"
#include "support/test_support.h"
#include "support/tiny_model.h"

namespace {

namespace fs = std::filesystem;
using style::ModelKind;

constexpr int kT = mocap_test::kSinusoidT, kD = mocap_test::kSinusoidD;

// A port nobody listens on now (the kernel's pick for port 0).
int FreePort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

style::ModelOptions Tiny(ModelKind kind) { return mocap_test::TinyModel(kind); }

style::TrainOptions Quick(int epochs) {
  style::TrainOptions t;
  t.epochs = epochs;
  t.batch = 5;  // 24 windows: batches of 5 (shares 2 + 3) and a last one of 4 (2 + 2)
  t.lr = 5e-3;
  t.seed = 11;
  t.patience = 0;
  return t;
}

style::TrainHooks Rank(int rank, int port, double timeout_s = 30) {
  style::TrainHooks h;
  h.dist.enabled = true;
  h.dist.rank = rank;
  h.dist.world = 2;
  h.dist.master_addr = "127.0.0.1";
  h.dist.master_port = port;
  h.dist.timeout_s = timeout_s;
  return h;
}

// Numbers of every log row of a phase ("train" or "val"), row by row.
std::vector<std::vector<double>> Rows(const std::string& run, const std::string& phase) {
  std::ifstream in(run + "/log.csv");
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(phase + ",", 0) != 0) continue;
    std::istringstream f(line);
    std::string cell;
    std::getline(f, cell, ',');
    std::vector<double> v;
    while (std::getline(f, cell, ',')) v.push_back(std::stod(cell));
    rows.push_back(v);
  }
  return rows;
}

// The model's output on fixed input: reconstructions, or a classifier's probabilities.
std::vector<float> Probe(const std::string& file) {
  const auto m = style::Model::Load(file);
  std::vector<float> w(2 * kT * kD);
  for (std::size_t i = 0; i < w.size(); ++i) w[i] = 5.0f + std::sin(0.1f * static_cast<float>(i));
  if (m.info().options.kind != ModelKind::kClassifier) return m.Reconstruct(w);
  std::vector<float> probs;
  m.Classify(w, &probs);
  return probs;
}

void ExpectClose(const std::vector<std::vector<double>>& a,
                 const std::vector<std::vector<double>>& b, double rel) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].size(), b[i].size());
    for (std::size_t k = 0; k < a[i].size(); ++k)
      EXPECT_NEAR(a[i][k], b[i][k], rel * (1.0 + std::abs(b[i][k]))) << "row " << i << " col " << k;
  }
}

struct TwoRanks {
  style::TrainResult r0, r1;
};

TwoRanks TrainTwoRanks(const std::string& data, const std::string& run0, const std::string& run1,
                       const style::ModelOptions& m, const style::TrainOptions& t) {
  const int port = FreePort();
  auto f1 =
      std::async(std::launch::async, [&] { return style::Train(data, run1, m, t, Rank(1, port)); });
  TwoRanks r;
  r.r0 = style::Train(data, run0, m, t, Rank(0, port));
  r.r1 = f1.get();
  return r;
}

class TwoRanksVsOne : public ::testing::TestWithParam<ModelKind> {};

TEST_P(TwoRanksVsOne, EqualASingleProcessOnTheWholeBatch) {
  const auto kind = GetParam();
  const std::string tag = style::ToString(kind);
  const auto data = mocap_test::MakeSinusoidWindows("dist_data_" + tag, 24, 9, 0, 0.1);
  const auto single = mocap_test::TempDir("dist_single_" + tag);
  const auto run0 = mocap_test::TempDir("dist_rank0_" + tag);
  const auto run1 = mocap_test::TempDir("dist_rank1_" + tag);
  fs::remove_all(run1);
  const auto one = style::Train(data, single, Tiny(kind), Quick(3));
  const auto two = TrainTwoRanks(data, run0, run1, Tiny(kind), Quick(3));
  EXPECT_EQ(one.world, 1);
  EXPECT_EQ(two.r0.world, 2);
  EXPECT_EQ(two.r0.steps, 15);
  EXPECT_EQ(two.r1.steps, 15);
  // Same weights on both ranks, bit for bit; rank 1 wrote nothing.
  EXPECT_EQ(two.r0.weights_fnv, two.r1.weights_fnv);
  EXPECT_FALSE(fs::exists(run1)) << "rank 1 must not write its run folder";
  // The global losses per step and the validation means match the single process.
  ExpectClose(Rows(run0, "train"), Rows(single, "train"), 2e-4);
  ExpectClose(Rows(run0, "val"), Rows(single, "val"), 2e-4);
  EXPECT_EQ(two.r0.best_epoch, one.best_epoch);
  const auto a = Probe(single + "/checkpoint.pt"), b = Probe(run0 + "/checkpoint.pt");
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_NEAR(a[i], b[i], 2e-3) << i;
}

INSTANTIATE_TEST_SUITE_P(Kinds, TwoRanksVsOne,
                         ::testing::Values(ModelKind::kModel2, ModelKind::kSvae, ModelKind::kModel1,
                                           ModelKind::kClassifier),
                         [](const auto& param_info) { return style::ToString(param_info.param); });

TEST(Distributed, ResumeOnTwoRanksContinuesTheRun) {
  // 2 ranks stop mid-epoch at step 7 (rank 0 checkpoints), both resume from rank 0's folder to
  // the end of 3 epochs; the result equals an unbroken single-process run.
  const auto data = mocap_test::MakeSinusoidWindows("dist_data_resume", 24, 9, 0, 0.1);
  const auto single = mocap_test::TempDir("dist_resume_single");
  const auto run0 = mocap_test::TempDir("dist_resume_rank0");
  const auto run1 = mocap_test::TempDir("dist_resume_rank1");
  fs::remove_all(run1);
  style::Train(data, single, Tiny(ModelKind::kModel2), Quick(3));
  auto t = Quick(3);
  t.max_steps = 7;
  const auto part = TrainTwoRanks(data, run0, run1, Tiny(ModelKind::kModel2), t);
  EXPECT_EQ(part.r0.stop_reason, "max steps");
  style::ResumeOptions ro;
  ro.max_steps = 0;
  const int port = FreePort();
  auto f1 = std::async(std::launch::async, [&] { return style::Resume(run0, ro, Rank(1, port)); });
  const auto r0 = style::Resume(run0, ro, Rank(0, port));
  const auto r1 = f1.get();
  EXPECT_EQ(r0.steps, 15);
  EXPECT_EQ(r0.weights_fnv, r1.weights_fnv);
  ExpectClose(Rows(run0, "train"), Rows(single, "train"), 2e-4);
  const auto a = Probe(single + "/checkpoint.pt"), b = Probe(run0 + "/checkpoint.pt");
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_NEAR(a[i], b[i], 2e-3) << i;
}

TEST(Distributed, ARankThatCannotStartStopsTheOthers) {
  const auto data = mocap_test::MakeSinusoidWindows("dist_data_bad", 24, 9, 0, 0.1);
  const auto run0 = mocap_test::TempDir("dist_bad_rank0");
  const int port = FreePort();
  const auto start = std::chrono::steady_clock::now();
  auto f1 = std::async(std::launch::async, [&] {
    return style::Train(data + "/missing", run0 + "-1", Tiny(ModelKind::kModel2), Quick(1),
                        Rank(1, port));
  });
  try {
    style::Train(data, run0, Tiny(ModelKind::kModel2), Quick(1), Rank(0, port));
    ADD_FAILURE() << "rank 0 trained although rank 1 failed";
  } catch (const mocap::Error& e) {
    EXPECT_NE(std::string(e.what()).find("another rank failed to start"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(f1.get(), mocap::Error);  // with its own message (no manifest.json)
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(20));
}

TEST(Distributed, APeerThatDiesStopsTheOtherWithAnError) {
  // Rank 1 fails at its third step (its process group goes away with it, as when a process
  // dies: the sockets close). Rank 0 must stop with an error, well within the timeout, and
  // never hang. tests/dist_kill.sh does the same with kill -9 on real processes.
  const auto data = mocap_test::MakeSinusoidWindows("dist_data_die", 24, 9, 0, 0.1);
  const auto run0 = mocap_test::TempDir("dist_die_rank0");
  const int port = FreePort();
  auto h1 = Rank(1, port);
  h1.progress = [](const style::Progress& p) {
    if (p.global_step == 3) throw std::runtime_error("rank 1 dies");
  };
  auto f1 = std::async(std::launch::async, [&] {
    return style::Train(data, run0 + "-1", Tiny(ModelKind::kModel2), Quick(50), h1);
  });
  const auto start = std::chrono::steady_clock::now();
  try {
    style::Train(data, run0, Tiny(ModelKind::kModel2), Quick(50), Rank(0, port, 30));
    ADD_FAILURE() << "rank 0 finished although rank 1 died";
  } catch (const mocap::Error& e) {
    EXPECT_NE(std::string(e.what()).find("rank 0"), std::string::npos) << e.what();
  }
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(25));
  EXPECT_THROW(f1.get(), std::runtime_error);
}

TEST(Distributed, OptionsFromTheEnvironment) {
  ::setenv("RANK", "3", 1);
  ::setenv("WORLD_SIZE", "4", 1);
  ::setenv("MASTER_ADDR", "10.0.0.7", 1);
  ::setenv("MASTER_PORT", "23456", 1);
  auto d = style::DistFromEnvironment(-1, -1, "", -1, 60);
  EXPECT_EQ(d.rank, 3);
  EXPECT_EQ(d.world, 4);
  EXPECT_EQ(d.master_addr, "10.0.0.7");
  EXPECT_EQ(d.master_port, 23456);
  d = style::DistFromEnvironment(1, -1, "host0", 29500, 60);  // explicit options win
  EXPECT_EQ(d.rank, 1);
  EXPECT_EQ(d.master_addr, "host0");
  EXPECT_EQ(d.master_port, 29500);
  ::setenv("RANK", "4", 1);
  EXPECT_THROW(style::DistFromEnvironment(-1, -1, "", -1, 60), mocap::UsageError);
  ::setenv("RANK", "x", 1);
  EXPECT_THROW(style::DistFromEnvironment(-1, -1, "", -1, 60), mocap::UsageError);
  for (const char* v : {"RANK", "WORLD_SIZE", "MASTER_ADDR", "MASTER_PORT"}) ::unsetenv(v);
}

}  // namespace
