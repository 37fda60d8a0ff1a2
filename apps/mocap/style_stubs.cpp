// The model subcommands as `mocap` lists them: each hands the whole command line over to
// `mocap-style` (the executable beside this one, which links LibTorch), so that `mocap` itself
// starts without loading torch. `mocap train --help` prints mocap-style's full help.
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "command.h"
#include "style_commands.h"

namespace mocap_cli {
namespace {

int HandOver(int argc, char** argv) {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  const auto target =
      (ec ? std::filesystem::path(argv[0]).parent_path() : self.parent_path()) / "mocap-style";
#ifndef MOCAP_WITH_TORCH
  (void)argc;
  std::cerr << "mocap: '" << (argc > 1 ? argv[1] : "")
            << "' needs the model commands, which this build does not have (configured with "
               "-DMOCAP_WITH_TORCH=OFF)\n";
  return kUsage;
#else
  std::vector<char*> args(argv, argv + argc);
  args.push_back(nullptr);
  ::execv(target.c_str(), args.data());
  std::cerr << "mocap: cannot start " << target.string() << ": " << std::strerror(errno) << "\n";
  return kBadInput;
#endif
}

struct Stubs {
  Stubs() {
    for (const auto& c : kStyleCommands) {
      const StyleCommand cmd = c;
      Registrar(cmd.order, [cmd](CLI::App& app, Common&) {
        auto* sub = app.add_subcommand(cmd.name, cmd.summary);
        sub->set_help_flag();  // mocap-style prints the help
        sub->allow_extras();
        sub->prefix_command();
        return Command{sub, [] { return HandOver(HandOverArgs().argc, HandOverArgs().argv); }};
      });
    }
  }
};
const Stubs stubs;

}  // namespace
}  // namespace mocap_cli
