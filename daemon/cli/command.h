#pragma once
// Subcommands of the `changemon` tool register themselves with CHANGEMON_COMMAND in their own
// file (cmd_<name>.cpp); main.cpp only dispatches. Adding a subcommand touches no other file.

#include <map>
#include <string>

namespace changemon::cli {

using CommandFn = int (*)(int argc, char** argv);  // argv[0] is the subcommand name

struct Command {
  std::string summary;
  CommandFn run;
};

std::map<std::string, Command>& commandRegistry();

struct CommandRegistration {
  CommandRegistration(const char* name, const char* summary, CommandFn fn) {
    commandRegistry()[name] = Command{summary, fn};
  }
};

}  // namespace changemon::cli

#define CHANGEMON_COMMAND(name, summary, fn)                                           \
  static const ::changemon::cli::CommandRegistration changemon_command_registration_ { \
    name, summary, fn                                                                  \
  }
