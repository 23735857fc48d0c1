// loadAppConfig(): the file, then each --set, then the relations between keys; every problem
// found on the way is reported in one ConfigError.
#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <yaml-cpp/eventhandler.h>

#include "daemon/config/app_config.h"
#include "daemon/config/config_keys.h"
#include "daemon/config/config_load_visitor.h"

namespace changemon {
namespace {

using config_detail::ConfigSource;
using config_detail::LoadReport;
using config_detail::LoadVisitor;

constexpr const char* kSetSource = "--set";

std::string readFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw ConfigError(path + ": cannot read config file (it is a directory)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path + ": cannot read config file (" + std::strerror(errno) + ")");
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw ConfigError(path + ": cannot read config file");
  return ss.str();
}

std::string yamlErrorText(const YAML::Exception& e) {
  // e.what() repeats the position; msg is the bare reason.
  return e.msg.empty() ? std::string(e.what()) : e.msg;
}

// A hint for the commonest cause of a YAML syntax error in a hand-edited file.
std::string tabHint(const std::string& text, const YAML::Mark& mark) {
  if (mark.is_null()) return "";
  size_t begin = 0;
  for (int line = 0; line < mark.line && begin != std::string::npos; ++line) {
    begin = text.find('\n', begin);
    if (begin != std::string::npos) ++begin;
  }
  if (begin == std::string::npos) return "";
  size_t indent_end = text.find_first_not_of(" \t", begin);
  std::string indent =
      text.substr(begin, indent_end == std::string::npos ? std::string::npos : indent_end - begin);
  return indent.find('\t') == std::string::npos ? "" : " (indent with spaces: YAML forbids tabs)";
}

// Counts the documents of a YAML text, stopping at `limit`. yaml-cpp's LoadAll never returns on
// some inputs (a lone "," yields empty documents forever until memory runs out: found by the
// config_loader fuzz smoke driver), so the loader never calls it. `second_line` gets the 1-based
// line where a second document starts (0 if unknown).
class DocumentCounter : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark& mark) override {
    if (++documents == 2 && !mark.is_null()) second_line = mark.line + 1;
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}

  int documents = 0;
  int second_line = 0;
};

void applyText(const std::string& text, const std::string& name, AppConfig* config,
               LoadReport* report) {
  YAML::Node first;
  DocumentCounter counter;
  try {
    std::istringstream in(text);
    YAML::Parser parser(in);
    while (counter.documents < 2 && parser.HandleNextDocument(counter)) {
    }
    if (counter.documents == 1) first = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    std::string where = name;
    if (!e.mark.is_null())
      where += ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1);
    throw ConfigError(where + ": YAML syntax error: " + yamlErrorText(e) + tabHint(text, e.mark));
  }
  if (counter.documents == 0) return;  // an empty file (or only comments): all defaults
  if (counter.documents > 1)
    throw ConfigError(name +
                      (counter.second_line ? ":" + std::to_string(counter.second_line) : "") +
                      ": more than one YAML document; a config file holds one");
  const YAML::Node& root = first;
  if (root.IsNull()) return;
  if (!root.IsMap()) {
    const YAML::Mark m = root.Mark();
    std::string sections;
    for (const auto& k : report->known_paths)
      if (k.find('.') == std::string::npos) sections += (sections.empty() ? "" : ", ") + k;
    throw ConfigError(name + (m.is_null() ? "" : ":" + std::to_string(m.line + 1)) +
                      ": expected a mapping of the sections " + sections + ", got " +
                      LoadVisitor::describe(root));
  }
  LoadVisitor visitor(root, "", ConfigSource{name, true}, report);
  config->visit(visitor);
  visitor.finish();
}

std::string trim(const std::string& s) {
  size_t b = s.find_first_not_of(" \t"), e = s.find_last_not_of(" \t");
  return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

// A --set path as a nested mapping {a: {b: {c: value}}}, so it goes through the same loader.
YAML::Node nest(const std::vector<std::string>& keys, size_t i, const YAML::Node& value) {
  if (i == keys.size()) return value;
  YAML::Node map(YAML::NodeType::Map);
  map[keys[i]] = nest(keys, i + 1, value);
  return map;
}

void applySet(const std::string& assignment, AppConfig* config, LoadReport* report) {
  auto fail = [&](const std::string& path, const std::string& what) {
    report->problems.push_back({0, std::string(kSetSource) + " " + path + ": " + what});
  };
  const size_t eq = assignment.find('=');
  const std::string path = trim(assignment.substr(0, eq));
  if (eq == std::string::npos || path.empty()) {
    fail(assignment, "expected key.path=value (e.g. mapping.resolution=0.05)");
    return;
  }
  std::vector<std::string> keys;
  for (size_t start = 0;;) {
    size_t dot = path.find('.', start);
    keys.push_back(path.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (keys.back().empty()) return fail(path, "empty key name in the path");
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  const std::string value_text = trim(assignment.substr(eq + 1));
  YAML::Node value;
  try {
    value = YAML::Load(value_text);
  } catch (const YAML::Exception& e) {
    return fail(path,
                "cannot read the value \"" + value_text + "\" as YAML (" + yamlErrorText(e) + ")");
  }
  LoadVisitor visitor(nest(keys, 0, value), "", ConfigSource{kSetSource, false}, report);
  config->visit(visitor);
  visitor.finish();
}

// --- relations between keys -------------------------------------------------------------

// How a problem about `path` starts: "file:12: path: " / "--set path: " / "path: " (default).
std::string lead(const LoadReport& report, const std::string& path) {
  auto it = report.origin.find(path);
  if (it == report.origin.end()) return path + ": ";
  return it->second + (it->second == kSetSource ? " " : ": ") + path + ": ";
}

std::string originOf(const LoadReport& report, const std::string& path) {
  auto it = report.origin.find(path);
  return it == report.origin.end() ? "default" : it->second;
}

void requireLess(LoadReport* report, const std::string& a_path, double a, const std::string& b_path,
                 double b, const std::string& unit) {
  if (a < b) return;
  const bool a_set = report->origin.count(a_path), b_set = report->origin.count(b_path);
  // Blame the key the user touched; of two, the --set one, else the later one (b).
  const bool blame_a = a_set && (!b_set || (originOf(*report, a_path) == kSetSource &&
                                            originOf(*report, b_path) != kSetSource));
  const std::string as = config_detail::formatNumber(a, false) + unit;
  const std::string bs = config_detail::formatNumber(b, false) + unit;
  if (blame_a)
    report->problems.push_back({0, lead(*report, a_path) + as + " must be less than " + b_path +
                                       ", which is " + bs + " (" + originOf(*report, b_path) +
                                       ")"});
  else
    report->problems.push_back({0, lead(*report, b_path) + bs + " must be greater than " + a_path +
                                       ", which is " + as + " (" + originOf(*report, a_path) +
                                       ")"});
}

void requireNonEmpty(LoadReport* report, const std::string& path, const std::string& value) {
  if (value.empty()) report->problems.push_back({0, lead(*report, path) + "must not be empty"});
}

void requireLcmUrl(LoadReport* report, const std::string& path, const std::string& value) {
  if (value.find("://") == std::string::npos)
    report->problems.push_back(
        {0, lead(*report, path) + "\"" + value +
                "\" is not an LCM URL (provider://address?options, e.g. udpm://239.255.76.67:7667 "
                "or file:///path/log.lcmlog?mode=r)"});
}

void checkRelations(const AppConfig& c, LoadReport* report) {
  requireLess(report, "mapping.min_range", c.mapping.min_range, "mapping.max_range",
              c.mapping.max_range, " m");
  requireLess(report, "detection.evidence_min_range", c.detection.evidence_min_range,
              "detection.evidence_max_range", c.detection.evidence_max_range, " m");
  requireLess(report, "detection.logodds_min", c.detection.logodds_min, "detection.logodds_max",
              c.detection.logodds_max, "");
  requireLcmUrl(report, "lcm.input_url", c.lcm.input_url);
  requireLcmUrl(report, "lcm.output_url", c.lcm.output_url);
  const std::vector<std::pair<std::string, std::string>> channels = {
      {"lcm.frames_channel", c.lcm.frames_channel},
      {"lcm.events_channel", c.lcm.events_channel},
      {"lcm.status_channel", c.lcm.status_channel},
      {"lcm.instances_channel", c.lcm.instances_channel},
      {"lcm.query_channel", c.lcm.query_channel}};
  for (size_t i = 0; i < channels.size(); ++i) {
    requireNonEmpty(report, channels[i].first, channels[i].second);
    for (size_t j = 0; j < i; ++j)
      if (!channels[i].second.empty() && channels[i].second == channels[j].second)
        report->problems.push_back({0, lead(*report, channels[i].first) + "\"" +
                                           channels[i].second + "\" is also " + channels[j].first +
                                           "; each message type needs its own channel"});
  }
  requireNonEmpty(report, "state.directory", c.state.directory);
}

std::string joinProblems(const std::vector<config_detail::ConfigProblem>& problems) {
  constexpr size_t kShown = 12;
  std::string text;
  for (size_t i = 0; i < problems.size() && i < kShown; ++i)
    text += (i ? "\n" : "") + problems[i].text;
  if (problems.size() > kShown)
    text += "\n... and " + std::to_string(problems.size() - kShown) + " more problems";
  return text;
}

}  // namespace

std::vector<std::string> configKeyPaths() {
  std::vector<std::string> paths;
  config_detail::KeyCollector collector(&paths);
  AppConfig config;
  config.visit(collector);
  return paths;
}

AppConfig loadAppConfig(const std::string& file, const std::vector<std::string>& sets) {
  return parseAppConfig(file.empty() ? "" : readFile(file), file, sets);
}

AppConfig parseAppConfig(const std::string& yaml_text, const std::string& source_name,
                         const std::vector<std::string>& sets) {
  AppConfig config;
  LoadReport report;
  report.known_paths = configKeyPaths();
  applyText(yaml_text, source_name, &config, &report);
  // Problems of the file in file order (the visit order would jump around).
  std::stable_sort(report.problems.begin(), report.problems.end(),
                   [](const auto& a, const auto& b) { return a.line < b.line; });
  for (const auto& assignment : sets) applySet(assignment, &config, &report);
  if (report.problems.empty()) checkRelations(config, &report);
  if (!report.problems.empty()) throw ConfigError(joinProblems(report.problems));
  return config;
}

}  // namespace changemon
