#include "daemon/util/arg_parser.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>

namespace changemon {

ArgParser::ArgParser(std::string program, std::string summary)
    : program_(std::move(program)), summary_(std::move(summary)) {}

void ArgParser::flag(const std::string& name, const std::string& help, bool* out) {
  specs_.push_back({name, "", help, Spec::kFlag, out, false});
}
void ArgParser::option(const std::string& name, const std::string& metavar, const std::string& help,
                       std::string* out) {
  specs_.push_back({name, metavar, help, Spec::kOption, out, false});
}
void ArgParser::repeated(const std::string& name, const std::string& metavar,
                         const std::string& help, std::vector<std::string>* out) {
  specs_.push_back({name, metavar, help, Spec::kRepeated, out, false});
}
void ArgParser::positional(const std::string& name, const std::string& help, std::string* out,
                           bool required) {
  specs_.push_back({name, "", help, Spec::kPositional, out, required});
}

const ArgParser::Spec* ArgParser::findOption(const std::string& name) const {
  for (const auto& s : specs_)
    if (s.kind != Spec::kPositional && s.name == name) return &s;
  return nullptr;
}

std::string ArgParser::usage() const {
  std::string u = "usage: " + program_;
  for (const auto& s : specs_)
    if (s.kind == Spec::kPositional) u += s.required ? " " + s.name : " [" + s.name + "]";
  u += " [options]\n" + summary_ + "\n";
  for (const auto& s : specs_) {
    std::string left = s.kind == Spec::kPositional ? s.name : "--" + s.name;
    if (!s.metavar.empty()) left += " " + s.metavar;
    char line[512];
    std::snprintf(line, sizeof line, "  %-26s %s%s\n", left.c_str(), s.help.c_str(),
                  s.kind == Spec::kRepeated ? " (repeatable)" : "");
    u += line;
  }
  u += "  --help                     show this help\n";
  return u;
}

std::optional<int> ArgParser::parse(int argc, char** argv) {
  size_t next_positional = 0;
  std::vector<const Spec*> positionals;
  for (const auto& s : specs_)
    if (s.kind == Spec::kPositional) positionals.push_back(&s);
  std::vector<bool> seen(positionals.size(), false);
  auto fail = [&](const std::string& msg) {
    std::fprintf(stderr, "%s: %s\n\n%s", program_.c_str(), msg.c_str(), usage().c_str());
    return 2;
  };
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::fputs(usage().c_str(), stdout);
      return 0;
    }
    if (arg.size() > 2 && arg.compare(0, 2, "--") == 0) {
      std::string name = arg.substr(2), value;
      bool has_value = false;
      if (auto eq = name.find('='); eq != std::string::npos) {
        value = name.substr(eq + 1);
        name = name.substr(0, eq);
        has_value = true;
      }
      const Spec* spec = findOption(name);
      if (!spec) return fail("unknown option --" + name);
      if (spec->kind == Spec::kFlag) {
        if (has_value) return fail("--" + name + " takes no value");
        *static_cast<bool*>(spec->out) = true;
        continue;
      }
      if (!has_value) {
        if (i + 1 >= argc) return fail("--" + name + " needs a value (" + spec->metavar + ")");
        value = argv[++i];
      }
      if (spec->kind == Spec::kOption)
        *static_cast<std::string*>(spec->out) = value;
      else
        static_cast<std::vector<std::string>*>(spec->out)->push_back(value);
      continue;
    }
    if (next_positional >= positionals.size()) return fail("unexpected argument '" + arg + "'");
    seen[next_positional] = true;
    *static_cast<std::string*>(positionals[next_positional++]->out) = arg;
  }
  for (size_t k = 0; k < positionals.size(); ++k)
    if (positionals[k]->required && !seen[k]) return fail("missing " + positionals[k]->name);
  return std::nullopt;
}

bool parseOptionNumber(const std::string& option, const std::string& text, double* out) {
  errno = 0;
  char* end = nullptr;
  double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || errno != 0) {
    std::fprintf(stderr, "--%s: '%s' is not a number\n", option.c_str(), text.c_str());
    return false;
  }
  *out = v;
  return true;
}

bool parseOptionInteger(const std::string& option, const std::string& text, long long* out) {
  errno = 0;
  char* end = nullptr;
  long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno != 0) {
    std::fprintf(stderr, "--%s: '%s' is not an integer\n", option.c_str(), text.c_str());
    return false;
  }
  *out = v;
  return true;
}

}  // namespace changemon
