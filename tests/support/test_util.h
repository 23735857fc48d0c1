#pragma once
// Small helpers shared by the tests: temporary directories and running the project's binaries.

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace changemon::test {

// A fresh directory under the system temp dir, removed when the object goes out of scope.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "changemon-test-XXXXXX").string();
    char* made = mkdtemp(tmpl.data());
    path_ = made ? made : "";
  }
  ~TempDir() {
    std::error_code ec;
    if (!path_.empty()) std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  std::string operator/(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr interleaved
};

// Runs a shell command line, capturing stdout and stderr.
inline CommandResult runCommand(const std::string& command) {
  CommandResult r;
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
  int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// Single-quotes a string for the shell.
inline std::string shellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Wraps a shell command so it runs in a private network namespace whose loopback carries
// multicast: the only place tests may use LCM's udpm transport.
inline std::string inPrivateNetworkNamespace(const std::string& command) {
  return "unshare -rn sh -c " + shellQuote(
                                    "ip link set lo up && ip link set lo multicast on && "
                                    "ip route add 224.0.0.0/4 dev lo && " +
                                    command);
}

}  // namespace changemon::test
