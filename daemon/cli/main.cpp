// `changemon`: the operator's tool. Each subcommand lives in its own cmd_<name>.cpp.
#include <changemon/version.h>

#include <cstdio>
#include <cstring>

#include "daemon/cli/command.h"

namespace changemon::cli {

std::map<std::string, Command>& commandRegistry() {
  static std::map<std::string, Command> registry;
  return registry;
}

namespace {
void printUsage(FILE* out) {
  std::fprintf(
      out, "usage: changemon <command> [options]   (changemon <command> --help)\n\ncommands:\n");
  for (const auto& [name, command] : commandRegistry())
    std::fprintf(out, "  %-12s %s\n", name.c_str(), command.summary.c_str());
  std::fprintf(out, "\n  --version    print the version\n");
}
}  // namespace
}  // namespace changemon::cli

int main(int argc, char** argv) {
  using namespace changemon::cli;
  if (argc < 2) {
    printUsage(stderr);
    return 2;
  }
  if (!std::strcmp(argv[1], "--version")) {
    std::printf("changemon %s\n", CHANGEMON_VERSION);
    return 0;
  }
  if (!std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    printUsage(stdout);
    return 0;
  }
  auto it = commandRegistry().find(argv[1]);
  if (it == commandRegistry().end()) {
    std::fprintf(stderr, "changemon: unknown command '%s'\n\n", argv[1]);
    printUsage(stderr);
    return 2;
  }
  return it->second.run(argc - 1, argv + 1);
}
