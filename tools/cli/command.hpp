// How the `ugvmav` commands register themselves: each command's register<Name>(app, commands)
// adds its CLI11 subcommand with its options and help texts and appends what runs it; main()
// parses the command line and runs the one command whose subcommand was given.
#pragma once

#include <functional>
#include <vector>

namespace CLI {
class App;
}  // namespace CLI

namespace ugvmav::tools {

/// One registered command: its subcommand and what runs it once the options are parsed (the
/// exit code; bad input throws InputError or world::SceneError).
struct Command {
  CLI::App* subcommand = nullptr;
  std::function<int()> run;
};

/// The registered commands, in registration order (the order of `ugvmav --help`).
using Commands = std::vector<Command>;

}  // namespace ugvmav::tools
