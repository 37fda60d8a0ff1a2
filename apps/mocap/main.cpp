// mocap: motion capture I/O, features and style transfer from the shell.
#include <algorithm>
#include <exception>
#include <iostream>
#include <map>

#include "command.h"
#include "mocap/error.h"

namespace mocap_cli {

std::vector<Entry>& Registry() {
  static std::vector<Entry> entries;
  return entries;
}

Registrar::Registrar(int order, Setup setup) { Registry().push_back({order, std::move(setup)}); }

Args& HandOverArgs() {
  static Args args;
  return args;
}

}  // namespace mocap_cli

int main(int argc, char** argv) {
  using namespace mocap_cli;
  HandOverArgs() = {argc, argv};
  CLI::App app{
      "mocap: read, convert, featurize and style-transfer motion capture (BVH, glTF, NumPy).\n"
      "Exit codes: 0 ok, 1 bad input, 2 usage. '-' means standard input or output.",
      "mocap"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "mocap 0.1.0");
  Common common;
  auto& entries = Registry();
  std::sort(entries.begin(), entries.end(),
            [](const Entry& a, const Entry& b) { return a.order < b.order; });
  std::map<const CLI::App*, Runner> runners;
  for (auto& e : entries) {
    Command c = e.setup(app, common);
    if (c.sub) runners[c.sub] = std::move(c.run);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kOk : kUsage;
  }
  try {
    for (auto* sub : app.get_subcommands()) {
      auto it = runners.find(sub);
      if (it == runners.end()) continue;
      const int rc = it->second();
      FlushStandardOutput();  // output that did not arrive is not a success
      return rc;
    }
    std::cerr << "mocap: no subcommand\n";
    return kUsage;
  } catch (const mocap::UsageError& e) {
    std::cerr << "mocap: " << e.what() << "\n";
    return kUsage;
  } catch (const mocap::Error& e) {
    std::cerr << "mocap: " << e.what() << "\n";
    return kBadInput;
  } catch (const std::bad_alloc&) {
    std::cerr << "mocap: out of memory\n";
    return kBadInput;
  } catch (const std::exception& e) {
    std::cerr << "mocap: " << e.what() << "\n";
    return kBadInput;
  }
}
