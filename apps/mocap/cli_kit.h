// The pieces every subcommand shares, so that they read the same: the output option, the
// report flags, the frame syntax, and the report itself (JSON on standard output, or one
// message line on standard error).
#pragma once

#include <CLI/CLI.hpp>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "command.h"

namespace mocap_cli {

// -o/--out PATH (--output, its older spelling, still works).
inline CLI::Option* AddOut(CLI::App* sub, std::string* path, const std::string& what) {
  return sub->add_option("-o,--out,--output", *path, what);
}

// --json and -q/--quiet.
inline void AddReportFlags(CLI::App* sub, Common& common, const std::string& json_what,
                           const std::string& quiet_what = "print nothing but errors") {
  sub->add_flag("--json", common.json, json_what);
  sub->add_flag("-q,--quiet", common.quiet, quiet_what);
}

// The frame syntax of every command: 1-based frame numbers, inclusive ranges A:B (A: to the
// end, :B from the start) and comma-separated lists of both, e.g. "1,50,100:120". Returns the
// 0-based frames in the order given; throws UsageError naming `option` for anything else or a
// frame outside 1..num_frames.
std::vector<int> ParseFrames(const std::string& spec, int num_frames,
                             const std::string& option = "--frames");

// One contiguous range of the same syntax (a single A:B, A: , :B or A): the 0-based first frame
// and the count.
struct FrameRange {
  int first = 0;
  int count = 0;
};
FrameRange ParseFrameRange(const std::string& spec, int num_frames,
                           const std::string& option = "--frames");

// A number as an ostream writes it by default (6 significant digits), for messages.
inline std::string NumberText(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// What a command says when it is done: with --json, `report` on standard output (on standard
// error when standard output carries the command's data, `out` == "-"); else `message` on
// standard error unless --quiet. A lost write to standard output is exit 1.
inline void Report(const Common& common, const nlohmann::ordered_json& report,
                   const std::string& message, const std::string& out = "") {
  if (common.json) {
    (out == "-" ? std::cerr : std::cout) << report.dump(2) << "\n";
    FlushStandardOutput();
  } else if (!common.quiet && !message.empty()) {
    std::cerr << message << "\n";
  }
}

}  // namespace mocap_cli
