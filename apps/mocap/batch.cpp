// The batch mode of batch.h.
#include "batch.h"

#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <mutex>

#include "cli_kit.h"
#include "mocap/error.h"
#include "mocap/io.h"
#include "mocap/parallel.h"

namespace mocap_cli {

namespace fs = std::filesystem;

ProgressBar::ProgressBar(bool enabled, std::string unit)
    : enabled_(enabled), tty_(::isatty(2) != 0), unit_(std::move(unit)) {}

void ProgressBar::Update(int done, int total) {
  if (!enabled_ || total <= 0) return;
  const int pct = static_cast<int>(100LL * done / total);
  if (pct == last_ && done != total) return;
  if (!tty_ && pct / 25 == last_ / 25 && done != total) {
    last_ = pct;
    return;
  }
  last_ = pct;
  const int width = 30;
  const int fill = width * done / total;
  std::fprintf(stderr, "%s[%s%s] %3d%% %d/%d %s%s", tty_ ? "\r" : "",
               std::string(static_cast<std::size_t>(fill), '#').c_str(),
               std::string(static_cast<std::size_t>(width - fill), '.').c_str(), pct, done, total,
               unit_.c_str(), tty_ ? "" : "\n");
  if (done == total && tty_) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

namespace {
constexpr const char* kStem = "{stem}";

// Where a path leads, as fs::weakly_canonical says, with each folder resolved once: a library's
// thousands of files share a few folders, and resolving every file's path component by component
// cost eight system calls a file. A file that is itself a link, a path that ends in . or .., or one
// whose status cannot be read is resolved whole.
class Locator {
 public:
  std::string Of(const std::string& path) {
    std::error_code ec;
    const fs::path p(path);
    const fs::path name = p.filename();
    const auto st = fs::symlink_status(p, ec);
    if (ec || fs::is_symlink(st) || name.empty() || name == "." || name == "..")
      return fs::weakly_canonical(p, ec).string();
    const std::string parent = p.parent_path().string();
    auto it = folders_.find(parent);
    if (it == folders_.end())
      it = folders_.emplace(parent, fs::weakly_canonical(parent.empty() ? "." : parent, ec)).first;
    return (it->second / name).string();
  }

 private:
  std::map<std::string, fs::path> folders_;
};

bool NamesFolder(const std::string& out) {
  if (out.empty() || out == "-") return false;
  if (out.back() == '/') return true;
  std::error_code ec;
  return fs::is_directory(out, ec);
}
}  // namespace

bool IsBatchOutput(const std::string& out) {
  return out.find(kStem) != std::string::npos || NamesFolder(out);
}

std::vector<BatchJob> PlanBatch(const std::string& command, const std::vector<std::string>& inputs,
                                const std::string& out, const std::vector<std::string>& formats) {
  const std::string& ext = formats.front();
  std::string pattern = out;
  if (pattern.find(kStem) == std::string::npos) {
    if (pattern.back() != '/') pattern += '/';
    pattern += std::string(kStem) + ext;
  }
  std::vector<BatchJob> jobs;
  std::map<std::string, std::string> by_output;  // normalized output -> input
  for (const auto& in : inputs) {
    if (in == "-")
      throw mocap::UsageError(command + ": standard input cannot be one of many inputs");
    std::string o = pattern;
    const std::string stem = fs::path(in).stem().string();
    for (auto at = o.find(kStem); at != std::string::npos; at = o.find(kStem, at + stem.size()))
      o.replace(at, std::string(kStem).size(), stem);
    const std::string key = fs::path(o).lexically_normal().string();
    const auto [it, fresh] = by_output.emplace(key, in);
    if (!fresh)
      throw mocap::UsageError(command + ": " + it->second + " and " + in + " would both write " +
                              o);
    jobs.push_back({in, o, jobs.size()});
  }
  if (jobs.empty()) throw mocap::UsageError(command + ": no input files");
  OutputFormat(command, jobs.front().out, formats);
  std::map<std::string, std::string> inputs_at;  // where each input is -> as given
  Locator where;
  for (const auto& in : inputs) inputs_at.emplace(where.Of(in), in);
  for (const auto& j : jobs) {
    const auto it = inputs_at.find(where.Of(j.out));
    if (it != inputs_at.end())
      throw mocap::UsageError(command + ": " + j.out + " would overwrite the input " + it->second);
  }
  return jobs;
}

int RunBatch(const std::string& command, const std::vector<BatchJob>& jobs, int threads,
             const Common& common, const BatchStep& step) {
  // Many files in a row allocate and free the same large buffers: keep freed memory in the
  // heap instead of returning it to the system and faulting it in again (glibc), as `info` does.
  if (jobs.size() > 1) {
    mallopt(M_MMAP_THRESHOLD, 512 << 20);
    mallopt(M_TRIM_THRESHOLD, 1024 << 20);
  }
  // Folders first, once: the jobs then only write files.
  for (const auto& j : jobs) {
    const fs::path parent = fs::path(j.out).parent_path();
    std::error_code ec;
    if (!parent.empty() && !fs::is_directory(parent, ec)) {
      fs::create_directories(parent, ec);
      if (ec) throw mocap::IoError(parent.string() + ": cannot create the folder: " + ec.message());
    }
  }
  // Stale temporaries of the outputs, left by dead processes: one read of each folder now
  // instead of one per file written.
  {
    std::vector<std::string> outs;
    for (const auto& j : jobs) outs.push_back(j.out);
    mocap::RemoveStaleTemporariesOf(outs);
  }
  mocap::SetScanStaleEachFile(false);
  // One flush of each output file system at the end instead of an fsync per file.
  mocap::SetSyncEachFile(false);
  std::vector<BatchResult> results(jobs.size());
  std::vector<std::string> errors(jobs.size());
  std::vector<char> ok(jobs.size(), 0);
  ProgressBar bar(!common.quiet && !common.json && jobs.size() > 1, "files");
  std::mutex mutex;
  int done = 0;
  const int workers = std::max(1, threads);
  mocap::ParallelFor(workers, jobs.size(), [&](std::size_t i, int) {
    try {
      results[i] = step(jobs[i]);
      ok[i] = 1;
    } catch (const mocap::Error& e) {
      errors[i] = NamingFile(jobs[i].in, e.what());
    } catch (const std::bad_alloc&) {
      errors[i] = jobs[i].in + ": out of memory";
    }
    std::lock_guard<std::mutex> lock(mutex);
    bar.Update(++done, static_cast<int>(jobs.size()));
  });
  mocap::SetSyncEachFile(true);
  mocap::SetScanStaleEachFile(true);
  {
    std::vector<std::string> folders;
    for (const auto& j : jobs) {
      const std::string parent = fs::path(j.out).parent_path().string();
      folders.push_back(parent.empty() ? "." : parent);
    }
    std::sort(folders.begin(), folders.end());
    folders.erase(std::unique(folders.begin(), folders.end()), folders.end());
    for (const auto& f : folders) mocap::SyncFileSystemOf(f);
  }
  int failed = 0;
  nlohmann::ordered_json files = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    if (ok[i]) {
      if (!common.quiet)
        for (const auto& w : results[i].warnings) std::cerr << "mocap: " << w << "\n";
      if (common.json) files.push_back(results[i].report);
      continue;
    }
    ++failed;
    std::cerr << "mocap: " << errors[i] << "\n";
    if (common.json)
      files.push_back({{"in", jobs[i].in}, {"out", jobs[i].out}, {"error", errors[i]}});
  }
  const int written = static_cast<int>(jobs.size()) - failed;
  if (common.json) {
    nlohmann::ordered_json j;
    j["command"] = command;
    j["written"] = written;
    j["failed"] = failed;
    j["files"] = std::move(files);
    std::cout << j.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) << "\n";
    FlushStandardOutput();
  }
  if (failed > 0 || !common.quiet)
    std::cerr << command << ": wrote " << written << " of " << jobs.size() << " files"
              << (failed ? ", " + std::to_string(failed) + " failed" : std::string()) << "\n";
  return failed ? kBadInput : kOk;
}

FilesAndOutput SplitFilesAndOutput(const std::string& command,
                                   const std::vector<std::string>& files, const std::string& out) {
  if (out.empty() && files.size() < 2)
    throw mocap::UsageError(command + ": give an output, as the last file or with -o");
  return {std::vector<std::string>(files.begin(), out.empty() ? files.end() - 1 : files.end()),
          out.empty() ? files.back() : out};
}

OutputPlan PlanOutputs(const std::string& command, const std::vector<std::string>& inputs,
                       const std::string& out, const std::vector<std::string>& formats,
                       bool standard_output) {
  if (out.empty()) throw mocap::UsageError(command + ": no output file (-o)");
  if (IsBatchOutput(out)) return {true, PlanBatch(command, inputs, out, formats)};
  if (inputs.size() != 1)
    throw mocap::UsageError(command + ": " + std::to_string(inputs.size()) +
                            " inputs need an output folder (out/) or a pattern with {stem}");
  OutputFormat(command, out, formats, standard_output ? formats.front() : std::string());
  return {false, {{inputs.front(), out, 0}}};
}

void ReportOne(const Common& common, const BatchResult& result, const std::string& out) {
  if (!common.quiet)
    for (const auto& w : result.warnings) std::cerr << "mocap: " << w << "\n";
  Report(common, result.report, result.message, out);
}

int RunPlan(const std::string& command, const OutputPlan& plan, const Common& common,
            const BatchStep& step) {
  if (plan.batch) return RunBatch(command, plan.jobs, common.threads, common, step);
  ReportOne(common, step(plan.jobs.front()), plan.jobs.front().out);
  return kOk;
}

}  // namespace mocap_cli
