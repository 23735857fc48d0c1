// changemond's command line: --version, --print-config (with --set and --config) and
// configuration errors (exit 2, message naming key and line).
#include <changemon/version.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <sstream>

namespace {

struct RunResult {
  int exit_code;
  std::string output;  // stdout and stderr
};

RunResult run(const std::string& args) {
  std::string command = std::string(CHANGEMOND_BIN) + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return {-1, "popen failed"};
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) out.append(buf, n);
  int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(ChangemondCli, Version) {
  RunResult r = run("--version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.output, std::string("changemond ") + CHANGEMON_VERSION + "\n");
}

TEST(ChangemondCli, PrintConfigIsTheDocumentedDefault) {
  RunResult r = run("--print-config");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, readText(std::string(CHANGEMON_SOURCE_DIR) + "/config/changemond.yaml"));
}

TEST(ChangemondCli, PrintConfigShowsSetAndFileValues) {
  std::string file = testing::TempDir() + "changemond_cli_test.yaml";
  std::ofstream(file) << "mapping:\n  k_merge: 17\n";
  RunResult r =
      run("--config " + file +
          " --set mapping.resolution=0.05 --set 'mapping.monitored_categories=[book, cup]'"
          " --print-config");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("\n  resolution: 0.05\n"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\n  k_merge: 17\n"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\n  monitored_categories: [book, cup]\n"), std::string::npos)
      << r.output;
}

TEST(ChangemondCli, BadConfigExitsTwoNamingKeyAndLine) {
  std::string file = testing::TempDir() + "changemond_cli_bad.yaml";
  std::ofstream(file) << "mapping:\n  k_merge: 30\n  resolutoin: 0.05\n";
  RunResult r = run("--config " + file + " --print-config");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("changemond_cli_bad.yaml:3: mapping.resolutoin: unknown key"),
            std::string::npos)
      << r.output;
  r = run("--set mapping.resolution=0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--set mapping.resolution: 0 is out of range"), std::string::npos)
      << r.output;
  r = run("--config /nonexistent.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("/nonexistent.yaml"), std::string::npos) << r.output;
  r = run("--no-such-option");
  EXPECT_EQ(r.exit_code, 2);
}

}  // namespace
