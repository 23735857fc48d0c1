#pragma once
// The one command-line parser of both binaries: --name VALUE / --name=VALUE options, flags,
// repeatable options and positionals, with generated --help.

#include <optional>
#include <string>
#include <vector>

namespace changemon {

class ArgParser {
 public:
  ArgParser(std::string program, std::string summary);

  void flag(const std::string& name, const std::string& help, bool* out);
  void option(const std::string& name, const std::string& metavar, const std::string& help,
              std::string* out);
  void repeated(const std::string& name, const std::string& metavar, const std::string& help,
                std::vector<std::string>* out);
  void positional(const std::string& name, const std::string& help, std::string* out,
                  bool required = true);

  // Parses argv[1..argc). Returns an exit code when the program should stop now (0 after
  // --help, 2 after a usage error, which is printed to stderr), or nullopt to go on.
  std::optional<int> parse(int argc, char** argv);

  std::string usage() const;

 private:
  struct Spec {
    std::string name, metavar, help;
    enum Kind { kFlag, kOption, kRepeated, kPositional } kind;
    void* out;
    bool required;
  };
  const Spec* findOption(const std::string& name) const;

  std::string program_, summary_;
  std::vector<Spec> specs_;
};

// Parses a number for an option, naming the option in the error; returns false on error.
bool parseOptionNumber(const std::string& option, const std::string& text, double* out);
bool parseOptionInteger(const std::string& option, const std::string& text, long long* out);

}  // namespace changemon
