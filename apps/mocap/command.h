// Subcommand registry of the `mocap` CLI.
//
// Each cmd_*.cpp defines a static Registrar that adds its subcommand to CLI11 and returns the
// function to run when it is chosen. Exit codes, shared by every subcommand: 0 ok, 1 bad input
// (a file that does not parse, a missing file, a failed operation), 2 usage (bad flags).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace mocap_cli {

enum ExitCode : int { kOk = 0, kBadInput = 1, kUsage = 2 };

// Output formats are chosen by file extension ("out.glb"), so several commands ask this.
inline bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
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
