// Subcommand registry of the `mocap` CLI.
//
// Each cmd_*.cpp defines a static Registrar that adds its subcommand to CLI11 and returns the
// function to run when it is chosen. Exit codes, shared by every subcommand: 0 ok, 1 bad input
// (a file that does not parse, a missing file, a failed operation), 2 usage (bad flags).
#pragma once

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstring>
#include <functional>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include "mocap/bvh.h"
#include "mocap/error.h"
#include "mocap/io.h"

namespace mocap_cli {

enum ExitCode : int { kOk = 0, kBadInput = 1, kUsage = 2 };

// Output formats are chosen by file extension ("out.glb"), so several commands ask this.
inline bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// The output format of `path` for a command that writes `formats` (lower-case extensions with
// their dot, e.g. {".bvh", ".glb", ".gltf"}): the extension of the file name, compared without
// case ("out.GLB" is ".glb"); "-" (standard output) gives `standard_output` (empty: the
// command cannot write there). Anything else is a usage error that lists what the command
// writes.
inline std::string OutputFormat(const std::string& command, const std::string& path,
                                const std::vector<std::string>& formats,
                                const std::string& standard_output = "") {
  std::string list;
  for (const auto& f : formats) list += (list.empty() ? "" : ", ") + f;
  if (!standard_output.empty()) list += " or '-' (standard output)";
  if (path == "-") {
    if (standard_output.empty())
      throw mocap::UsageError(command + ": cannot write to standard output; it writes " + list);
    return standard_output;
  }
  const std::string ext = mocap::LowerExtension(path);
  for (const auto& f : formats)
    if (ext == f) return f;
  throw mocap::UsageError(
      command + ": cannot tell the format of '" + path + "' " +
      (ext.empty() ? std::string("(no extension)") : "(unknown extension " + ext + ")") +
      "; it writes " + list);
}

// A library message about a file's content, naming the file: the libraries that fit skeletons
// and motions do not know which file they came from. A message that already starts with the
// path is left as it is.
inline std::string NamingFile(const std::string& path, const std::string& what) {
  return what.rfind(path, 0) == 0 ? what : path + ": " + what;
}

// Runs `step` on what was read from `path`; a mocap::Error it throws (a usage error aside, which
// is the caller's, not the file's) comes back as one that names the file. Given the document
// the skeleton came from, a fault with the skeleton is located as FILE:LINE:COL at the joint it
// is about, or at the ROOT where the fault is with the skeleton as a whole.
template <class Step>
void NamingFileOnError(const std::string& path, const mocap::BvhDocument* doc, Step&& step) {
  try {
    step();
  } catch (const mocap::UsageError&) {
    throw;
  } catch (const mocap::SkeletonError& e) {
    const int n = doc ? static_cast<int>(doc->joints.size()) : 0;
    const int j = e.joint() >= 0 && e.joint() < n ? e.joint() : 0;
    if (n > 0 && doc->joints[j].line > 0)
      throw mocap::ParseError(path, doc->joints[j].line, doc->joints[j].column, e.what());
    throw mocap::Error(NamingFile(path, e.what()));
  } catch (const mocap::Error& e) {
    throw mocap::Error(NamingFile(path, e.what()));
  }
}
template <class Step>
void NamingFileOnError(const std::string& path, Step&& step) {
  NamingFileOnError(path, nullptr, std::forward<Step>(step));
}

// Flushes standard output and throws mocap::IoError (exit 1) if anything written to it was
// lost (a full disk, /dev/full, a closed pipe): a command never reports success for output
// that did not arrive.
inline void FlushStandardOutput() {
  errno = 0;
  std::cout.flush();
  if (!std::cout) {
    const int e = errno;
    throw mocap::IoError(std::string("-: cannot write standard output") +
                         (e ? std::string(": ") + std::strerror(e) : std::string()));
  }
}

// Flags every subcommand may share; subcommands bind the ones they use.
struct Common {
  bool quiet = false;
  bool json = false;
  int threads = 0;  // 0 = the subcommand's own default
};

using Runner = std::function<int()>;
struct Command {
  CLI::App* sub = nullptr;  // the subcommand created by the setup function
  Runner run;               // what to run when it is chosen
};
// Called once at start-up: adds a subcommand to `app` and returns it with its runner.
using Setup = std::function<Command(CLI::App& app, Common& common)>;

struct Registrar {
  Registrar(int order, Setup setup);
};

struct Entry {
  int order;
  Setup setup;
};
std::vector<Entry>& Registry();

// The process's command line, for subcommands that hand it over to another executable.
struct Args {
  int argc = 0;
  char** argv = nullptr;
};
Args& HandOverArgs();

}  // namespace mocap_cli
