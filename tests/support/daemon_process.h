#pragma once
// Running changemond (and lcm-logger, replay ...) as child processes in the service tests:
// spawn with output to a log file, wait with a timeout, read the status messages of an output
// log, re-run a test inside a private network namespace.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "daemon/lcm/frame_message.h"
#include "daemon/lcm/lcm_log.h"
#include "tests/support/test_util.h"

namespace changemon::test {

// Starts argv[0] (a path) with stdout and stderr appended to `log`.
inline pid_t spawnProcess(const std::vector<std::string>& args, const std::string& log) {
  pid_t pid = fork();
  if (pid == 0) {
    FILE* f = std::fopen(log.c_str(), "a");
    if (f) {
      dup2(fileno(f), 1);
      dup2(fileno(f), 2);
    }
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

// Exit code, or -signal, or -1000 on timeout (the process is then killed).
inline int waitForProcess(pid_t pid, double timeout_s) {
  auto deadline = std::chrono::steady_clock::now() +
                  std::chrono::milliseconds(static_cast<int64_t>(timeout_s * 1000));
  while (std::chrono::steady_clock::now() < deadline) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid)
      return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  return -1000;
}

inline std::string readTextFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Waits until `log` contains `text`; false on timeout.
inline bool waitForLogLine(const std::string& log, const std::string& text, double timeout_s) {
  auto deadline = std::chrono::steady_clock::now() +
                  std::chrono::milliseconds(static_cast<int64_t>(timeout_s * 1000));
  while (std::chrono::steady_clock::now() < deadline) {
    if (readTextFile(log).find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

// The CHANGEMON_STATUS messages of an LCM log, in order.
inline std::vector<status_t> statusesInLog(const std::string& output_log) {
  std::vector<status_t> out;
  LcmLogReader reader(output_log);
  while (auto m = reader.next()) {
    status_t s;
    if (m->channel == "CHANGEMON_STATUS" && decodeMessage(m->data, &s)) out.push_back(s);
  }
  return out;
}

// Follows a daemon's CHANGEMON_STATUS messages on a bus, handled on the caller's thread.
class StatusWatch {
 public:
  explicit StatusWatch(const std::string& url) : bus_(url) {
    if (bus_.good()) bus_.subscribe("CHANGEMON_STATUS", &StatusWatch::onStatus, this);
  }
  bool good() { return bus_.good(); }
  const std::vector<status_t>& seen() const { return seen_; }
  void forget() { seen_.clear(); }

  // Handles the bus until `done(newest status)` holds (true), or the timeout passes or
  // `give_up()` holds (false).
  template <class Done, class GiveUp>
  bool until(Done done, double timeout_s, GiveUp give_up) {
    auto deadline = std::chrono::steady_clock::now() +
                    std::chrono::milliseconds(static_cast<int64_t>(timeout_s * 1000));
    while (std::chrono::steady_clock::now() < deadline) {
      bus_.handleTimeout(5);
      if (!seen_.empty() && done(seen_.back())) return true;
      if (give_up()) return false;
    }
    return false;
  }
  template <class Done>
  bool until(Done done, double timeout_s) {
    return until(done, timeout_s, [] { return false; });
  }

 private:
  void onStatus(const lcm::ReceiveBuffer*, const std::string&, const status_t* s) {
    seen_.push_back(*s);
  }
  lcm::LCM bus_;
  std::vector<status_t> seen_;
};

inline int64_t rejectCountOf(const status_t& s, const std::string& reason) {
  for (int i = 0; i < s.num_reject_reasons; ++i)
    if (s.reject_reasons[i] == reason) return s.reject_counts[i];
  return 0;
}

// changemond's command line: input and output LCM URLs, state directory, then each
// "key=value" of `settings` as a --set.
inline std::vector<std::string> daemonCommand(const std::string& input_url,
                                              const std::string& output_url,
                                              const std::string& state_dir,
                                              const std::vector<std::string>& settings = {}) {
  std::vector<std::string> args = {CHANGEMOND_BIN,
                                   "--set",
                                   "lcm.input_url=" + input_url,
                                   "--set",
                                   "lcm.output_url=" + output_url,
                                   "--set",
                                   "state.directory=" + state_dir};
  for (const std::string& s : settings) {
    args.push_back("--set");
    args.push_back(s);
  }
  return args;
}

// The small clean lab scene the service tests share (seed 1, two passes of 90 frames), written
// into dir/scene; returns its scan log, or "" after recording a test failure.
inline std::string simulateLabScene(const std::string& dir) {
  auto sim = runCommand(std::string(CHANGEMON_BIN) +
                        " sim --preset lab --seed 1 --noise clean --frames-per-session 90 "
                        "--format lcmlog --out " +
                        shellQuote(dir + "/scene"));
  if (sim.exit_code != 0) {
    ADD_FAILURE() << "changemon sim failed: " << sim.output;
    return "";
  }
  return dir + "/scene/scan.lcmlog";
}

// The frames of a scan log's CHANGEMON_FRAMES channel, in log order.
inline std::vector<RawFrame> framesInLog(const std::string& log) {
  std::vector<RawFrame> frames;
  LcmLogReader reader(log);
  while (auto m = reader.next()) {
    rgbd_frame_t msg;
    if (m->channel == "CHANGEMON_FRAMES" && decodeMessage(m->data, &msg))
      frames.push_back(toRawFrame(msg));
  }
  return frames;
}

inline std::string selfExecutable() {
  char self[4096];
  ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0) return "";
  self[n] = 0;
  return self;
}

// For a test that needs udpm: outside the namespace, re-runs this binary's `test_name` inside a
// private network namespace (CHANGEMON_IN_NETNS=1) and checks that it passed; returns true when
// the caller is that outer run and should return. With `mount_namespace` the namespace also has
// its own mounts, so the test may mount a tmpfs (a small disk it can fill) without root. With
// `echo_output` the inner run's output is printed also when it passes (a test's measurements).
inline bool rerunInPrivateNetworkNamespace(const std::string& test_name,
                                           bool mount_namespace = false, bool echo_output = false) {
  if (std::getenv("CHANGEMON_IN_NETNS")) return false;
  std::string command =
      inPrivateNetworkNamespace("CHANGEMON_IN_NETNS=1 " + shellQuote(selfExecutable()) +
                                " --gtest_filter=" + shellQuote(test_name));
  const std::string plain = "unshare -rn ";
  if (mount_namespace && command.rfind(plain, 0) == 0)
    command.replace(0, plain.size(), "unshare -rnm ");
  auto r = runCommand(command);
  if (echo_output) std::fputs(r.output.c_str(), stdout);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("[  PASSED  ] 1 test"), std::string::npos) << r.output;
  return true;
}

}  // namespace changemon::test
