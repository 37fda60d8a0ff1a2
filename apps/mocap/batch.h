// Many inputs, one output each, in one process: the batch mode of convert, resample, mirror,
// retarget and render. The output is a pattern with {stem} (the input's file name without its
// extension) or a folder (an existing one, or a path ending in '/'), which gets
// FOLDER/{stem}EXT. Files run on --threads workers with one progress bar; a file that fails is
// reported and the others are still written; the exit code is 1 when any failed. Each file's
// output depends on that file alone, so the bytes written are the same for any --threads.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "command.h"

namespace mocap_cli {

// -j/--threads for a command with a batch mode.
inline CLI::Option* AddThreads(CLI::App* sub, Common& common) {
  return sub->add_option("-j,--threads", common.threads,
                         "with several inputs: files processed in parallel (default 1; the "
                         "bytes written are the same for any count)");
}

// The help of -o for a command with a batch mode: `what` for one input.
inline std::string BatchOutHelp(const std::string& what, bool standard_output = true) {
  return what + (standard_output ? " ('-' = standard output)" : "") +
         "; with several inputs, a folder (out/, NAME.EXT each) or a pattern with {stem}, the "
         "input's name without its extension (out/{stem}_new.EXT)";
}

// A one-line progress bar on standard error: redrawn in place on a terminal, else a plain line
// at each quarter (logs get no '\r' or escape codes). Not thread-safe: one caller at a time.
class ProgressBar {
 public:
  ProgressBar(bool enabled, std::string unit);
  void Update(int done, int total);

 private:
  bool enabled_, tty_;
  std::string unit_;
  int last_ = -1;
};

struct BatchJob {
  std::string in, out;
  std::size_t index = 0;  // the input's position in the command's list
};

// A command's positional files with the output last, unless -o gave it. Throws UsageError when
// there is no output.
struct FilesAndOutput {
  std::vector<std::string> inputs;
  std::string output;
};
FilesAndOutput SplitFilesAndOutput(const std::string& command,
                                   const std::vector<std::string>& files, const std::string& out);

// True when `out` asks for one output per input: it holds {stem} or names a folder.
bool IsBatchOutput(const std::string& out);

// The jobs for `inputs` under the output pattern or folder `out`; a folder's outputs get the
// first of `formats` (lower-case extensions with their dot), a pattern's must be one of them.
// Throws UsageError for a pattern of another format, when two inputs would write the same file,
// an output would overwrite an input, or an input is standard input.
std::vector<BatchJob> PlanBatch(const std::string& command, const std::vector<std::string>& inputs,
                                const std::string& out, const std::vector<std::string>& formats);

// What one job did: its report (JSON) and the message its single-file run prints.
struct BatchResult {
  nlohmann::ordered_json report;
  std::string message;
  std::vector<std::string> warnings = {};  // printed in input order, unless --quiet
};
using BatchStep = std::function<BatchResult(const BatchJob&)>;

// Runs `step` for every job on `threads` workers (0 = 1). A mocap::Error from a job (usage
// errors about the file included, such as a frame range beyond its frames) fails that job
// alone. At the end, in input order: each failure on standard error; with --json one object
// {"command", "written", "failed", "files": [report or {"in", "out", "error"}]} on standard
// output; a summary line on standard error unless --quiet (always when a job failed). Returns
// 0, or 1 when any job failed.
int RunBatch(const std::string& command, const std::vector<BatchJob>& jobs, int threads,
             const Common& common, const BatchStep& step);

// Where a command with a batch mode writes: a batch (PlanBatch) when `out` is a folder or a
// {stem} pattern; else exactly one input, one job, written to `out` (one of `formats`, or '-'
// when `standard_output`). Throws UsageError for anything else, before any work is done.
struct OutputPlan {
  bool batch = false;
  std::vector<BatchJob> jobs;
};
OutputPlan PlanOutputs(const std::string& command, const std::vector<std::string>& inputs,
                       const std::string& out, const std::vector<std::string>& formats,
                       bool standard_output);

// What a single-file run prints: its warnings (unless --quiet), then Report.
void ReportOne(const Common& common, const BatchResult& result, const std::string& out);

// Runs a plan: RunBatch on --threads, or the one job reported with ReportOne.
int RunPlan(const std::string& command, const OutputPlan& plan, const Common& common,
            const BatchStep& step);

// PlanOutputs, then RunPlan.
inline int RunOneOrBatch(const std::string& command, const std::vector<std::string>& inputs,
                         const std::string& out, const std::vector<std::string>& formats,
                         bool standard_output, const Common& common, const BatchStep& step) {
  return RunPlan(command, PlanOutputs(command, inputs, out, formats, standard_output), common,
                 step);
}

}  // namespace mocap_cli
