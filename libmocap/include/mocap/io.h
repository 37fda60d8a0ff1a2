// File helpers shared by every writer: whole-file reads, atomic writes, and their temporaries.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace mocap {

// The extension of a path's file name, lower-cased, with its dot (".glb" for "a/B.GLB"); ""
// when the file name has none. What writers and readers choose a format by.
std::string LowerExtension(const std::string& path);

// Reads a whole file ("-" reads standard input). Throws mocap::IoError.
std::string ReadFileToString(const std::string& path);
// Writes PATH atomically: a temporary file in the same folder, flushed, then renamed over PATH,
// so a failure never leaves a half-written PATH. "-" writes to standard output. The temporary
// (TemporaryPath) is removed on every exit path the writer sees: a failed write, close or
// rename, and SIGINT, SIGTERM or SIGHUP while it exists (RegisterTemporary). Before writing,
// stale temporaries of PATH left by dead processes are removed (RemoveStaleTemporaries).
void WriteFileAtomic(const std::string& path, std::string_view bytes);

// Whether AtomicFile::Commit flushes each file to disk (fsync) before its rename: on by
// default. The rename alone already makes a write all-or-nothing for every process that reads
// the file; the fsync adds durability across a power loss. A batch that writes thousands of
// files turns it off and calls SyncFileSystemOf once at the end: one flush instead of one per
// file (bench/batch.sh: the per-file flushes were half of a Bandai-to-glTF batch).
void SetSyncEachFile(bool on);
// Flushes the file system that holds PATH (a file or a folder) to disk (syncfs). Throws
// IoError if PATH cannot be opened.
void SyncFileSystemOf(const std::string& path);

// The one atomic writer, for output written in pieces (WriteFileAtomic and the .npy writer use
// it): the constructor removes stale temporaries of PATH and creates a registered temporary
// beside it; Write appends (buffered, 1 MiB); Commit flushes, syncs, closes and renames it over
// PATH. Destroyed without Commit (an error, an exception), it removes the temporary, and PATH is
// as it was. Not for "-". Throws IoError naming PATH.
class AtomicFile {
 public:
  explicit AtomicFile(const std::string& path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  void Write(const void* data, std::size_t bytes);
  void Commit();
  const std::string& path() const { return path_; }

 private:
  void Raw(const char* data, std::size_t bytes);
  void Flush();
  void Abandon() noexcept;
  std::string path_, tmp_;
  int fd_ = -1;
  int slot_ = -1;
  std::string buffer_;
};

// --- Temporaries of atomic writers ----------------------------------------------------------

// A new temporary name beside PATH: "PATH.tmp-PID-RAND" (PID this process, RAND random).
std::string TemporaryPath(const std::string& path);

// Registers a temporary so that SIGINT, SIGTERM or SIGHUP, arriving while it is registered,
// unlinks it: the handler (async-signal-safe) unlinks every registered temporary, restores the
// signal's default action and raises it again, so the process still ends by that signal. A
// signal whose handler was set by someone else (not the default action, e.g. a training loop
// that stops on Ctrl-C) is left alone, and so is an ignored one. Up to 64 temporaries at a
// time; beyond that a temporary is simply not registered. Returns a slot for
// UnregisterTemporary (-1 when not registered). Thread-safe.
int RegisterTemporary(const std::string& path);
// Forgets a slot (after the temporary was renamed into place or removed). -1 is ignored.
void UnregisterTemporary(int slot);

// Removes stale temporaries of PATH: files in PATH's folder named "NAME.tmp-PID-RAND" (NAME
// PATH's file name, PID and RAND decimal) whose process no longer exists (kill(PID, 0) fails
// with ESRCH). A live process's temporary, this process's own, and anything else are kept.
// Returns how many were removed; never throws.
int RemoveStaleTemporaries(const std::string& path);
// The same for many paths, with one read of each of their folders: what a batch does once
// before writing, instead of a read of the folder per file (quadratic in a folder's files).
int RemoveStaleTemporariesOf(const std::vector<std::string>& paths);
// Whether AtomicFile removes stale temporaries of its path before writing: on by default. A
// batch turns it off while it writes, after RemoveStaleTemporariesOf its outputs.
void SetScanStaleEachFile(bool on);

}  // namespace mocap
