// Atomic writes and their temporaries: cleaned on signals, stale ones of dead processes removed.
#include "mocap/io.h"
#include "mocap/error.h"
#include "mocap/npy.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "mocap/bvh.h"
#include "mocap/canonical.h"
#include "mocap/synth.h"
#include "support/test_support.h"

namespace {

namespace fs = std::filesystem;

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::set<std::string> Names(const std::string& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.insert(e.path().filename().string());
  return out;
}

// Waits (up to 20 s) for a file in `dir` whose name starts with `prefix`; "" when none came.
std::string WaitForFile(const std::string& dir, const std::string& prefix) {
  for (int i = 0; i < 2000; ++i) {
    for (const auto& n : Names(dir))
      if (n.rfind(prefix, 0) == 0) return n;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return "";
}

// The id of a process that has exited and been reaped.
pid_t DeadPid() {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return pid;
}

// A child that writes `out` with the test pause, killed by `sig` while its temporary exists:
// it ends by that signal, leaves no temporary, and the old contents of `out` stay.
void KillMidWrite(int sig, bool npy = false) {
  const std::string dir = mocap_test::TempDir("io-kill");
  const std::string out = dir + "/out.glb";
  std::ofstream(out) << "old";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::setenv("MOCAP_TEST_WRITE_PAUSE_MS", "20000", 1);
    try {
      if (npy) {
        const std::vector<float> v(25000, 1.0f);
        mocap::WriteNpy(out, mocap::NpyType::Float32, {25000}, v.data());
      } else {
        mocap::WriteFileAtomic(out, std::string(100000, 'x'));
      }
    } catch (...) {
      ::_exit(3);
    }
    ::_exit(0);
  }
  const std::string tmp = WaitForFile(dir, "out.glb.tmp-" + std::to_string(child) + "-");
  EXPECT_NE(tmp, "") << "the child never made its temporary";
  ::kill(child, sig);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFSIGNALED(status)) << "status " << status;
  if (WIFSIGNALED(status)) {
    EXPECT_EQ(WTERMSIG(status), sig);
  }
  EXPECT_EQ(Names(dir), (std::set<std::string>{"out.glb"}));
  EXPECT_EQ(ReadAll(out), "old");
}

TEST(AtomicWrite, SigtermMidWriteLeavesNoTemporary) { KillMidWrite(SIGTERM); }
TEST(AtomicWrite, SigintMidWriteLeavesNoTemporary) { KillMidWrite(SIGINT); }
TEST(AtomicWrite, SighupMidWriteLeavesNoTemporary) { KillMidWrite(SIGHUP); }
// The .npy writer goes through the same AtomicFile, so its temporaries are watched too.
TEST(AtomicWrite, SigtermMidNpyWriteLeavesNoTemporary) { KillMidWrite(SIGTERM, true); }

// Written in pieces (small ones buffered, a large one straight through), the file is their
// concatenation; abandoned (no Commit), the old file stays and no temporary is left.
TEST(AtomicWrite, PiecesCommittedOrAbandoned) {
  const std::string dir = mocap_test::TempDir("io-pieces");
  const std::string out = dir + "/out.bin";
  std::ofstream(out) << "old";
  std::string want;
  {
    mocap::AtomicFile f(out);
    for (int i = 0; i < 1000; ++i) {
      const std::string piece(static_cast<std::size_t>(i % 7 + 1), static_cast<char>('a' + i % 26));
      f.Write(piece.data(), piece.size());
      want += piece;
    }
    const std::string big(3 << 20, 'z');
    f.Write(big.data(), big.size());
    want += big;
    f.Write("end", 3);
    want += "end";
    EXPECT_EQ(ReadAll(out), "old") << "nothing in place before Commit";
    f.Commit();
    EXPECT_THROW(f.Write("x", 1), mocap::Error);
  }
  EXPECT_TRUE(ReadAll(out) == want);
  {
    mocap::AtomicFile f(out);
    f.Write("new", 3);
  }
  EXPECT_TRUE(ReadAll(out) == want) << "abandoned: the file as it was";
  EXPECT_EQ(Names(dir), (std::set<std::string>{"out.bin"}));
}

std::atomic<int> g_interrupts{0};
extern "C" void CountInterrupt(int) { ++g_interrupts; }

TEST(AtomicWrite, AHandlerSomeoneElseInstalledIsKept) {
  // A program that handles SIGINT itself (as `mocap train` does, to stop at the next step)
  // keeps its handler: the write goes on and completes.
  const std::string dir = mocap_test::TempDir("io-handler");
  const std::string out = dir + "/ckpt.pt";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::signal(SIGINT, CountInterrupt);
    ::setenv("MOCAP_TEST_WRITE_PAUSE_MS", "1500", 1);
    try {
      mocap::WriteFileAtomic(out, "new");
    } catch (...) {
      ::_exit(3);
    }
    ::_exit(g_interrupts == 1 ? 0 : 4);
  }
  EXPECT_NE(WaitForFile(dir, "ckpt.pt.tmp-"), "");
  ::kill(child, SIGINT);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status)) << "status " << status;
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_EQ(Names(dir), (std::set<std::string>{"ckpt.pt"}));
  EXPECT_EQ(ReadAll(out), "new");
}

TEST(AtomicWrite, CliKilledMidWriteLeavesNoTemporary) {
  // The same through a command: `mocap retarget` writing its BVH, killed with SIGTERM.
  const std::string dir = mocap_test::TempDir("io-cli-kill");
  mocap::SynthOptions so;
  so.frames = 10;
  mocap::WriteBvhFile(mocap::FromSkeletonMotion(mocap::Mocap21Skeleton(),
                                                mocap::SynthesizeClip("walk", "sad", 1, so).motion),
                      dir + "/in.bvh");
  const std::string bin = mocap_test::MocapBinary();
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::setenv("MOCAP_TEST_WRITE_PAUSE_MS", "20000", 1);
    ::execl(bin.c_str(), bin.c_str(), "retarget", (dir + "/in.bvh").c_str(),
            (dir + "/out.bvh").c_str(), "-q", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  EXPECT_NE(WaitForFile(dir, "out.bvh.tmp-" + std::to_string(child) + "-"), "");
  ::kill(child, SIGTERM);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) << "status " << status;
  EXPECT_EQ(Names(dir), (std::set<std::string>{"in.bvh"}));
}

TEST(AtomicWrite, StaleTemporariesOfDeadProcessesAreRemovedByTheNextWrite) {
  const std::string dir = mocap_test::TempDir("io-stale");
  const std::string dead = std::to_string(DeadPid());
  const std::string self = std::to_string(::getpid());
  const std::vector<std::string> kept = {
      "out.bvh.tmp-" + self + "-42",      // a live process (this one)
      "out.bvh.tmp-1-7",                  // a live process (init)
      "other.bvh.tmp-" + dead + "-3",     // another output's
      "out.bvh.tmp-" + dead + "-x",       // not a temporary's name
      "out.bvh.tmp-" + dead,              // no random part
      "out.bvh.tmp-" + dead + "-5.keep",  // not a temporary's name
  };
  const std::string stale = "out.bvh.tmp-" + dead + "-123456";
  for (const auto& n : kept) std::ofstream(dir + "/" + n) << "k";
  std::ofstream(dir + "/" + stale) << "s";
  fs::create_directory(dir + "/out.bvh.tmp-" + dead + "-9");  // a folder: kept
  mocap::WriteFileAtomic(dir + "/out.bvh", "data");
  std::set<std::string> want(kept.begin(), kept.end());
  want.insert("out.bvh");
  want.insert("out.bvh.tmp-" + dead + "-9");
  EXPECT_EQ(Names(dir), want);
  EXPECT_EQ(ReadAll(dir + "/out.bvh"), "data");
  // Called directly: counts what it removed.
  std::ofstream(dir + "/" + stale) << "s";
  std::ofstream(dir + "/out.bvh.tmp-" + dead + "-77") << "s";
  EXPECT_EQ(mocap::RemoveStaleTemporaries(dir + "/out.bvh"), 2);
  EXPECT_EQ(mocap::RemoveStaleTemporaries(dir + "/out.bvh"), 0);
  EXPECT_EQ(Names(dir), want);
  EXPECT_EQ(mocap::RemoveStaleTemporaries("-"), 0);
  EXPECT_EQ(mocap::RemoveStaleTemporaries(dir + "/none/out.bvh"), 0);
}

TEST(AtomicWrite, ABatchRemovesTheStaleTemporariesOfAllItsOutputsInOnePass) {
  const std::string a = mocap_test::TempDir("io-stale-many-a");
  const std::string b = mocap_test::TempDir("io-stale-many-b");
  const std::string dead = std::to_string(DeadPid());
  const std::string self = std::to_string(::getpid());
  for (const auto& n : {"x.glb.tmp-" + dead + "-1", "y.glb.tmp-" + dead + "-2",
                        "x.glb.tmp-" + self + "-3", "z.glb.tmp-" + dead + "-4"})
    std::ofstream(a + "/" + n) << "t";
  std::ofstream(b + "/w.tmp-1.glb.tmp-" + dead + "-5") << "t";  // a name holding ".tmp-"
  EXPECT_EQ(mocap::RemoveStaleTemporariesOf(
                {a + "/x.glb", a + "/y.glb", b + "/w.tmp-1.glb", "-", a + "/"}),
            3);
  // z.glb is not an output of this batch, and this process's own temporary stays.
  EXPECT_EQ(Names(a),
            (std::set<std::string>{"x.glb.tmp-" + self + "-3", "z.glb.tmp-" + dead + "-4"}));
  EXPECT_TRUE(Names(b).empty());
  // While a batch writes, the writer does not look again.
  std::ofstream(a + "/q.bvh.tmp-" + dead + "-6") << "t";
  mocap::SetScanStaleEachFile(false);
  mocap::WriteFileAtomic(a + "/q.bvh", "data");
  mocap::SetScanStaleEachFile(true);
  EXPECT_EQ(Names(a).count("q.bvh.tmp-" + dead + "-6"), 1u);
  mocap::WriteFileAtomic(a + "/q.bvh", "data");
  EXPECT_EQ(Names(a).count("q.bvh.tmp-" + dead + "-6"), 0u);
}

TEST(AtomicWrite, TemporaryNamesAndSlots) {
  const std::string t = mocap::TemporaryPath("/x/out.bin");
  const std::string head = "/x/out.bin.tmp-" + std::to_string(::getpid()) + "-";
  ASSERT_EQ(t.rfind(head, 0), 0u) << t;
  EXPECT_GT(t.size(), head.size());
  EXPECT_EQ(t.find_first_not_of("0123456789", head.size()), std::string::npos) << t;
  // 64 slots, reused once unregistered; an over-long path is not registered.
  std::vector<int> slots;
  for (int i = 0; i < 64; ++i)
    slots.push_back(mocap::RegisterTemporary("/x/t" + std::to_string(i)));
  for (int s : slots) EXPECT_GE(s, 0);
  EXPECT_EQ(mocap::RegisterTemporary("/x/one-too-many"), -1);
  mocap::UnregisterTemporary(slots[10]);
  EXPECT_EQ(mocap::RegisterTemporary("/x/again"), slots[10]);
  for (int s : slots) mocap::UnregisterTemporary(s);
  EXPECT_EQ(mocap::RegisterTemporary(std::string(5000, 'a')), -1);
  mocap::UnregisterTemporary(-1);
}

// Without the per-file fsync (a batch's setting) a commit is still all-or-nothing and complete;
// the file system flush at the end names a path it cannot open.
TEST(AtomicWrite, WithoutSyncEachFileCommitsTheSameBytes) {
  const std::string dir = mocap_test::TempDir("atomic-nosync");
  mocap::SetSyncEachFile(false);
  mocap::WriteFileAtomic(dir + "/a.txt", "batch bytes");
  mocap::SetSyncEachFile(true);
  EXPECT_EQ(mocap::ReadFileToString(dir + "/a.txt"), "batch bytes");
  EXPECT_NO_THROW(mocap::SyncFileSystemOf(dir));
  EXPECT_THROW(mocap::SyncFileSystemOf(dir + "/no/such/folder"), mocap::IoError);
}

}  // namespace
