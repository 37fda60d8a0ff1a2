#include "mocap/io.h"

#include <dirent.h>
#include <fcntl.h>
#include <pthread.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <iostream>
#include <iterator>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <string>

#include "mocap/error.h"

namespace mocap {
namespace {

// AtomicFile::Commit's fsync (SetSyncEachFile).
std::atomic<bool> g_sync_each_file{true};
// AtomicFile's look for stale temporaries of its path (SetScanStaleEachFile).
std::atomic<bool> g_scan_stale_each_file{true};

// --- Registered temporaries, unlinked by the signal handler ---------------------------------
//
// Fixed storage, so that the handler touches nothing but lock-free atomics and plain bytes:
// a slot is free (0), being filled (1) or registered (2); its path is written before the
// state becomes 2 and is left alone until the state leaves 2.
static_assert(ATOMIC_INT_LOCK_FREE == 2, "the signal handler needs lock-free atomics");
constexpr int kSlots = 64;
constexpr std::size_t kSlotPath = 4096;
struct TempSlot {
  std::atomic<int> state{0};
  char path[kSlotPath];
};
TempSlot g_slots[kSlots];
constexpr int kCleanSignals[] = {SIGINT, SIGTERM, SIGHUP};
std::mutex g_install_mutex;

extern "C" void UnlinkTemporariesAndReraise(int sig) {
  for (auto& slot : g_slots)
    if (slot.state.load(std::memory_order_acquire) == 2) ::unlink(slot.path);
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  ::sigaction(sig, &dfl, nullptr);
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, sig);
  ::pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
  ::raise(sig);  // the default action: the process ends by this signal, as it would have
}

// Puts the handler on each signal whose action is still the default one; a handler someone
// else installed, or an ignored signal, is left as it is.
void InstallCleanupHandlers() {
  std::lock_guard<std::mutex> lock(g_install_mutex);
  for (int sig : kCleanSignals) {
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) != 0) continue;
    if ((old.sa_flags & SA_SIGINFO) != 0 || old.sa_handler != SIG_DFL) continue;
    struct sigaction sa {};
    sa.sa_handler = UnlinkTemporariesAndReraise;
    sigfillset(&sa.sa_mask);  // one handler at a time
    sa.sa_flags = SA_RESTART;
    ::sigaction(sig, &sa, nullptr);
  }
}

// Test hook: MOCAP_TEST_WRITE_PAUSE_MS=N makes WriteFileAtomic wait N milliseconds after its
// temporary is written and before it is renamed (so a test can signal a writer mid-write).
void TestPauseAfterTemporary() {
  const char* env = std::getenv("MOCAP_TEST_WRITE_PAUSE_MS");
  if (!env || !*env) return;
  const long ms = std::strtol(env, nullptr, 10);
  if (ms <= 0) return;
  struct timespec ts {
    ms / 1000, (ms % 1000) * 1000000L
  };
  while (::nanosleep(&ts, &ts) != 0 && errno == EINTR) {
  }
}

bool AllDigits(const char* s, std::size_t n) {
  if (n == 0) return false;
  for (std::size_t i = 0; i < n; ++i)
    if (s[i] < '0' || s[i] > '9') return false;
  return true;
}

}  // namespace

std::string TemporaryPath(const std::string& path) {
  // One random_device read per thread, not per file (its setup cost 1.4% of a batch convert),
  // and a process-wide count so that two names of one process never meet.
  thread_local std::mt19937_64 gen{(static_cast<std::uint64_t>(std::random_device{}()) << 32) ^
                                   std::random_device{}()};
  static std::atomic<std::uint64_t> count{0};
  const std::uint64_t n = (gen() & 0xFFFFFFFFull) ^ (count.fetch_add(1) << 32);
  return path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(n);
}

int RegisterTemporary(const std::string& path) {
  if (path.size() + 1 > kSlotPath) return -1;
  InstallCleanupHandlers();
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (!g_slots[i].state.compare_exchange_strong(expected, 1, std::memory_order_acq_rel)) continue;
    std::memcpy(g_slots[i].path, path.c_str(), path.size() + 1);
    g_slots[i].state.store(2, std::memory_order_release);
    return i;
  }
  return -1;
}

void UnregisterTemporary(int slot) {
  if (slot < 0 || slot >= kSlots) return;
  g_slots[slot].state.store(0, std::memory_order_release);
}

int RemoveStaleTemporaries(const std::string& path) { return RemoveStaleTemporariesOf({path}); }

int RemoveStaleTemporariesOf(const std::vector<std::string>& paths) {
  // The file names to look for, by folder: one read of each folder for all of them.
  std::map<std::string, std::set<std::string>> by_dir;
  for (const auto& path : paths) {
    if (path.empty() || path == "-") continue;
    const std::size_t slash = path.rfind('/');
    const std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
    if (name.empty()) continue;  // PATH names a folder
    by_dir[slash == std::string::npos ? std::string(".")
                                      : (slash == 0 ? "/" : path.substr(0, slash))]
        .insert(name);
  }
  const pid_t self = ::getpid();
  int removed = 0;
  for (const auto& [dir, names] : by_dir) {
    DIR* d = ::opendir(dir.c_str());
    if (!d) continue;
    while (const struct dirent* e = ::readdir(d)) {
      const char* entry = e->d_name;
      const char* tmp = nullptr;  // the last ".tmp-"
      for (const char* at = std::strstr(entry, ".tmp-"); at; at = std::strstr(at + 1, ".tmp-"))
        tmp = at;
      if (!tmp || names.count(std::string(entry, static_cast<std::size_t>(tmp - entry))) == 0)
        continue;
      const char* rest = tmp + 5;  // PID-RAND
      const char* dash = std::strchr(rest, '-');
      if (!dash) continue;
      const std::size_t pid_len = static_cast<std::size_t>(dash - rest);
      if (!AllDigits(rest, pid_len) || pid_len > 9 || !AllDigits(dash + 1, std::strlen(dash + 1)))
        continue;
      const long pid = std::strtol(std::string(rest, pid_len).c_str(), nullptr, 10);
      if (pid <= 0 || pid == static_cast<long>(self)) continue;
      if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // alive, unknown
      struct stat st {};
      if (::fstatat(::dirfd(d), entry, &st, AT_SYMLINK_NOFOLLOW) != 0 || !S_ISREG(st.st_mode))
        continue;
      if (::unlinkat(::dirfd(d), entry, 0) == 0) ++removed;
    }
    ::closedir(d);
  }
  return removed;
}

void SetScanStaleEachFile(bool on) { g_scan_stale_each_file.store(on, std::memory_order_relaxed); }

std::string LowerExtension(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  const std::size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot);
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return ext;
}

std::string ReadFileToString(const std::string& path) {
  if (path == "-") {
    std::string s((std::istreambuf_iterator<char>(std::cin)), std::istreambuf_iterator<char>());
    if (std::cin.bad()) throw IoError("-: cannot read standard input");
    return s;
  }
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw IoError(path + ": cannot open: " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || S_ISDIR(st.st_mode)) {
    ::close(fd);
    throw IoError(path + ": not a readable file");
  }
  std::string s;
  s.resize(static_cast<std::size_t>(st.st_size));
  std::size_t got = 0;
  for (;;) {
    if (got == s.size()) s.resize(s.size() + 65536);  // file grew, or a pipe / proc file
    const ssize_t n = ::read(fd, &s[got], s.size() - got);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int e = errno;
      ::close(fd);
      throw IoError(path + ": read failed: " + std::strerror(e));
    }
    if (n == 0) break;
    got += static_cast<std::size_t>(n);
  }
  ::close(fd);
  s.resize(got);
  return s;
}

void WriteFileAtomic(const std::string& path, std::string_view bytes) {
  if (path == "-") {
    std::cout.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    std::cout.flush();
    if (!std::cout) throw IoError("-: cannot write standard output");
    return;
  }
  AtomicFile f(path);
  f.Write(bytes.data(), bytes.size());
  f.Commit();
}

AtomicFile::AtomicFile(const std::string& path) : path_(path) {
  if (path == "-") throw UsageError("-: an atomic file needs a path, not standard output");
  if (g_scan_stale_each_file.load(std::memory_order_relaxed)) RemoveStaleTemporaries(path);
  tmp_ = TemporaryPath(path);
  // Registered before it exists, so that no moment leaves it unwatched.
  slot_ = RegisterTemporary(tmp_);
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    const int e = errno;
    UnregisterTemporary(slot_);
    throw IoError(path + ": cannot create: " + std::strerror(e));
  }
}

AtomicFile::~AtomicFile() { Abandon(); }

void AtomicFile::Abandon() noexcept {
  if (fd_ >= 0) {
    ::close(fd_);
    ::unlink(tmp_.c_str());
    fd_ = -1;
  }
  UnregisterTemporary(slot_);
  slot_ = -1;
}

void AtomicFile::Raw(const char* p, std::size_t bytes) {
  std::size_t done = 0;
  while (done < bytes) {
    const ssize_t n = ::write(fd_, p + done, bytes - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int e = errno;
      Abandon();
      throw IoError(path_ + ": write failed: " + std::strerror(e));
    }
    done += static_cast<std::size_t>(n);
  }
}

void SetSyncEachFile(bool on) { g_sync_each_file.store(on, std::memory_order_relaxed); }

void SyncFileSystemOf(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0)
    throw IoError(path + ": cannot open it to flush its file system: " + std::strerror(errno));
  const int rc = ::syncfs(fd);
  const int e = errno;
  ::close(fd);
  if (rc != 0) throw IoError(path + ": flushing its file system failed: " + std::strerror(e));
}

void AtomicFile::Flush() {
  Raw(buffer_.data(), buffer_.size());
  buffer_.clear();
}

void AtomicFile::Write(const void* data, std::size_t bytes) {
  if (fd_ < 0) throw Error(path_ + ": written after it was committed or abandoned");
  constexpr std::size_t kBuffer = 1 << 20;
  const char* p = static_cast<const char*>(data);
  if (buffer_.size() + bytes > kBuffer) Flush();
  if (bytes >= kBuffer)
    Raw(p, bytes);  // a large piece goes straight through
  else
    buffer_.append(p, bytes);
}

void AtomicFile::Commit() {
  if (fd_ < 0) throw Error(path_ + ": committed twice, or after a failed write");
  Flush();
  TestPauseAfterTemporary();
  if (g_sync_each_file.load(std::memory_order_relaxed) && ::fsync(fd_) != 0 && errno != EINVAL) {
    // fsync can fail on odd file systems; the close/rename still decide success.
  }
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) {
    const int e = errno;
    ::unlink(tmp_.c_str());
    UnregisterTemporary(slot_);
    slot_ = -1;
    throw IoError(path_ + ": close failed: " + std::strerror(e));
  }
  if (::rename(tmp_.c_str(), path_.c_str()) != 0) {
    const int e = errno;
    ::unlink(tmp_.c_str());
    UnregisterTemporary(slot_);
    slot_ = -1;
    throw IoError(path_ + ": cannot rename into place: " + std::strerror(e));
  }
  UnregisterTemporary(slot_);
  slot_ = -1;
}

}  // namespace mocap
