// The YAML configuration: defaults, the documented file, every kind of error (with key path and
// file line), --set overrides, cross-field checks, and printConfig round trips.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "daemon/config/app_config.h"
#include "daemon/config/config_options.h"

namespace changemon {
namespace {

const std::string kDocumentedFile = std::string(CHANGEMON_SOURCE_DIR) + "/config/changemond.yaml";

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string writeConfig(const std::string& name, const std::string& text) {
  std::string path = testing::TempDir() + "config_test_" + name + ".yaml";
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// Every key as "path" -> value text, by a visitor independent of printConfig.
class Flattener {
 public:
  explicit Flattener(std::map<std::string, std::string>* out, std::string prefix = "")
      : out_(out), prefix_(std::move(prefix)) {}
  template <class T>
  void field(const std::string& name, T& v, const std::string&, const std::string&, double,
             double) {
    std::ostringstream ss;
    ss.precision(17);
    ss << v;
    (*out_)[prefix_ + name] = ss.str();
  }
  void field(const std::string& name, bool& v, const std::string&) {
    (*out_)[prefix_ + name] = v ? "true" : "false";
  }
  void field(const std::string& name, std::string& v, const std::string&) {
    (*out_)[prefix_ + name] = "'" + v + "'";
  }
  void field(const std::string& name, std::vector<std::string>& v, const std::string&) {
    std::string s;
    for (const auto& x : v) s += "'" + x + "' ";
    (*out_)[prefix_ + name] = s;
  }
  void choice(const std::string& name, std::string& v, const std::vector<std::string>&,
              const std::string&) {
    (*out_)[prefix_ + name] = v;
  }
  template <class Sub>
  void section(const std::string& name, Sub& sub, const std::string& = "") {
    Flattener child(out_, prefix_ + name + ".");
    sub.visit(child);
  }

 private:
  std::map<std::string, std::string>* out_;
  std::string prefix_;
};

std::map<std::string, std::string> flatten(AppConfig c) {
  std::map<std::string, std::string> out;
  Flattener f(&out);
  c.visit(f);
  return out;
}

// Sets every field to a valid value different from its default (in visit order, doubles grow
// with the field index, so min_range stays below max_range).
class Mutator {
 public:
  template <class T>
  void field(const std::string&, T& v, const std::string&, const std::string&, double lo,
             double hi) {
    // A different share of the range for each field, wrapping so that a config with many
    // fields stays inside every range.
    double f = 0.1 + std::fmod(0.013 * static_cast<double>(index_++), 0.8);
    T candidate = static_cast<T>(lo + (hi - lo) * f);
    if (candidate == v) candidate = static_cast<T>(v + 1 <= hi ? v + 1 : v - 1);
    v = candidate;
  }
  void field(const std::string&, bool& v, const std::string&) { v = !v; }
  void field(const std::string& name, std::string& v, const std::string&) {
    // Characters that need quoting or escaping in YAML, and a number-looking one.
    static const char* const kTricky[] = {
        "a: b # c", "'quoted' \"double\"", "tab\there", "true",
        "12",       "line\nbreak",         "[x, y]",    "  pad  "};
    v = std::string(kTricky[index_++ % 8]) + " " + name + "://x";
    if (name == "file") v += " caf\xc3\xa9 \xc2\x85nel \xe2\x80\xa8ls \xef\xbb\xbf";
  }
  void field(const std::string&, std::vector<std::string>& v, const std::string&) {
    v = {"cell phone", "a,b", "- dash", "", "null"};
  }
  void choice(const std::string&, std::string& v, const std::vector<std::string>& allowed,
              const std::string&) {
    v = allowed.back() == v ? allowed.front() : allowed.back();
  }
  template <class Sub>
  void section(const std::string&, Sub& sub, const std::string& = "") {
    sub.visit(*this);
  }

 private:
  int index_ = 0;
};

// The message of the ConfigError that loading `text` (or applying `sets`) raises.
std::string errorOf(const std::string& name, const std::string& text,
                    const std::vector<std::string>& sets = {}) {
  try {
    loadAppConfig(text.empty() && name.empty() ? "" : writeConfig(name, text), sets);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string errorOfSets(const std::vector<std::string>& sets) {
  try {
    loadAppConfig("", sets);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Config, DefaultsAreThePapersTable2) {
  AppConfig c;
  EXPECT_EQ(c.mapping.n_sample, 5000);
  EXPECT_EQ(c.mapping.k_merge, 30);
  EXPECT_DOUBLE_EQ(c.mapping.d_merge, 0.02);
  // The one deliberate departure: the paper's 1000 suits whole-room scans; objects here collect
  // hundreds of points per pass (InstanceRegistry's comment has the reasoning).
  EXPECT_EQ(c.mapping.n_discard, 100);
  EXPECT_EQ(c.detection.n_change, 5);
  EXPECT_EQ(c.detection.k_change, 30);
  EXPECT_DOUBLE_EQ(c.detection.r_change, 0.1);
  EXPECT_EQ(c.mapping.monitored_categories,
            (std::vector<std::string>{"book", "bottle", "cup", "chair", "keyboard", "laptop",
                                      "cell phone"}));
  EXPECT_EQ(c.lcm.frames_channel, "CHANGEMON_FRAMES");
  EXPECT_EQ(c.lcm.events_channel, "CHANGEMON_EVENTS");
  EXPECT_NE(c.lcm.input_url, c.lcm.output_url);
  EXPECT_EQ(c.logging.level, "info");
  EXPECT_EQ(flatten(loadAppConfig("")), flatten(AppConfig{}));
}

TEST(Config, DocumentedFileIsPrintConfigOfTheDefaults) {
  const std::string documented = readText(kDocumentedFile);
  ASSERT_FALSE(documented.empty()) << kDocumentedFile;
  // If this fails: changemond --print-config > config/changemond.yaml
  EXPECT_EQ(documented, printConfig(AppConfig{}));
  EXPECT_EQ(flatten(loadAppConfig(kDocumentedFile)), flatten(AppConfig{}));
}

TEST(Config, EveryPrintedKeyHasACommentAndEveryKeyIsPrinted) {
  std::istringstream in(printConfig(AppConfig{}));
  std::string line, previous;
  size_t keys = 0;
  while (std::getline(in, line)) {
    size_t start = line.find_first_not_of(' ');
    if (start != std::string::npos && line[start] != '#' && line.find(':') != std::string::npos) {
      ++keys;
      EXPECT_NE(previous.find("# "), std::string::npos) << "no comment above: " << line;
    }
    previous = line;
  }
  EXPECT_EQ(keys, configKeyPaths().size());
  EXPECT_NE(printConfig(AppConfig{})
                .find("  # voxel edge length of the labelled octree (m, 0.005 "
                      ".. 1)\n  resolution: 0.02\n"),
            std::string::npos);
}

TEST(Config, ParsesTextWithTheGivenSourceName) {
  EXPECT_EQ(parseAppConfig("mapping:\n  k_merge: 9\n", "inline").mapping.k_merge, 9);
  try {
    parseAppConfig("\nmapping:\n  k_merge: nine\n", "inline");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "inline:3: mapping.k_merge: expected an integer, got \"nine\"");
  }
}

TEST(Config, EmptyFileCommentsAndEmptySectionsKeepDefaults) {
  EXPECT_EQ(flatten(loadAppConfig(writeConfig("empty", ""))), flatten(AppConfig{}));
  EXPECT_EQ(flatten(loadAppConfig(writeConfig("comments", "# nothing\n\n# here\n"))),
            flatten(AppConfig{}));
  EXPECT_EQ(flatten(loadAppConfig(writeConfig("null_section", "mapping:\n  # resolution: 1\n"))),
            flatten(AppConfig{}));
}

TEST(Config, FileValuesOverrideOnlyTheirKeys) {
  AppConfig c = loadAppConfig(writeConfig("partial",
                                          "mapping:\n"
                                          "  resolution: 0.05\n"
                                          "  monitored_categories:\n"
                                          "    - book\n"
                                          "    - cell phone\n"
                                          "detection:\n"
                                          "  detector: knn\n"
                                          "logging:\n"
                                          "  event_lines: false\n"
                                          "  file: \"\"\n"
                                          "lcm:\n"
                                          "  input_url: file:///tmp/scan.lcmlog?mode=r\n"));
  EXPECT_DOUBLE_EQ(c.mapping.resolution, 0.05);
  EXPECT_EQ(c.mapping.monitored_categories, (std::vector<std::string>{"book", "cell phone"}));
  EXPECT_EQ(c.detection.detector, "knn");
  EXPECT_FALSE(c.logging.event_lines);
  EXPECT_EQ(c.lcm.input_url, "file:///tmp/scan.lcmlog?mode=r");
  AppConfig expected;
  expected.mapping.resolution = 0.05;
  expected.mapping.monitored_categories = {"book", "cell phone"};
  expected.detection.detector = "knn";
  expected.logging.event_lines = false;
  expected.lcm.input_url = "file:///tmp/scan.lcmlog?mode=r";
  EXPECT_EQ(flatten(c), flatten(expected));
}

TEST(ConfigOptions, TakesConfigAndRepeatedSetFromTheCommandLine) {
  std::string file = writeConfig("options", "mapping:\n  k_merge: 9\n  n_sample: 100\n");
  ConfigOptions options;
  ArgParser parser("test", "test");
  options.addTo(parser);
  std::vector<std::string> args = {"test",  "--config",           file,
                                   "--set", "mapping.k_merge=11", "--set=detection.detector=knn"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  ASSERT_FALSE(parser.parse(static_cast<int>(argv.size()), argv.data()).has_value());
  EXPECT_EQ(options.file, file);
  AppConfig c = options.load();
  EXPECT_EQ(c.mapping.k_merge, 11);
  EXPECT_EQ(c.mapping.n_sample, 100);
  EXPECT_EQ(c.detection.detector, "knn");
  options.sets.push_back("mapping.k_merge=0");
  EXPECT_THROW(options.load(), ConfigError);
}

TEST(ConfigErrors, UnknownKeyAtTopLevelSuggestsTheSection) {
  std::string e = errorOf("unknown_top", "detection:\n  n_change: 5\nmaping:\n  k_merge: 3\n");
  EXPECT_NE(e.find("config_test_unknown_top.yaml:3: maping: unknown key (did you mean mapping?)"),
            std::string::npos)
      << e;
}

TEST(ConfigErrors, UnknownNestedKeyNamesPathLineAndClosestKey) {
  std::string e = errorOf("unknown_nested",
                          "# comment\n"
                          "mapping:\n"
                          "  resolution: 0.05\n"
                          "\n"
                          "  resolutoin: 0.1\n");
  EXPECT_NE(e.find("config_test_unknown_nested.yaml:5: mapping.resolutoin: unknown key (did you "
                   "mean mapping.resolution?)"),
            std::string::npos)
      << e;
  // A key in the wrong section points to where it lives.
  e = errorOf("wrong_section", "detection:\n  resolution: 0.05\n");
  EXPECT_NE(e.find(":2: detection.resolution: unknown key (did you mean mapping.resolution?)"),
            std::string::npos)
      << e;
  // Nothing close: no suggestion.
  e = errorOf("far_key", "service:\n  zzzzzzzz: 1\n");
  EXPECT_NE(e.find(":2: service.zzzzzzzz: unknown key"), std::string::npos) << e;
  EXPECT_EQ(e.find("did you mean"), std::string::npos) << e;
}

TEST(ConfigErrors, WrongTypeNamesPathLineAndValue) {
  struct Case {
    std::string text, expected;
  };
  const Case cases[] = {
      {"mapping:\n  n_sample: many\n", ":2: mapping.n_sample: expected an integer, got \"many\""},
      {"mapping:\n  n_sample: 5000.5\n",
       ":2: mapping.n_sample: expected an integer, got \"5000.5\""},
      {"mapping:\n  n_sample: \"5000\"\n",
       ":2: mapping.n_sample: expected an integer, got the quoted string \"5000\""},
      {"\nmapping:\n  d_merge: far\n", ":3: mapping.d_merge: expected a number, got \"far\""},
      {"mapping:\n  d_merge: [1]\n", ":2: mapping.d_merge: expected a number, got a list"},
      {"logging:\n  event_lines: maybe\n",
       ":2: logging.event_lines: expected true or false, got \"maybe\""},
      {"mapping:\n  monitored_categories: book\n",
       ":2: mapping.monitored_categories: expected a list of strings (e.g. [book, cup]), got "
       "\"book\""},
      {"mapping:\n  monitored_categories:\n    - book\n    - {a: 1}\n",
       ":4: mapping.monitored_categories[1]: expected a string, got a mapping"},
      {"lcm:\n  input_url: [a, b]\n", ":2: lcm.input_url: expected a string, got a list"},
      {"mapping: 5\n", ":1: mapping: expected a section (a mapping of keys), got \"5\""},
      {"detection:\n  - knn\n",
       ":1: detection: expected a section (a mapping of keys), got a list"},
      {"logging:\n  level: [info]\n",
       ":2: logging.level: expected one of trace, debug, info, warn, error, got a list"},
  };
  int i = 0;
  for (const auto& c : cases) {
    std::string e = errorOf("type" + std::to_string(i++), c.text);
    EXPECT_NE(e.find(c.expected), std::string::npos)
        << "expected: " << c.expected << "\ngot: " << e;
  }
}

TEST(ConfigErrors, OutOfRangeAndChoiceNotAllowed) {
  std::string e = errorOf("range", "mapping:\n  k_merge: 30\n  resolution: 0\n");
  EXPECT_EQ(e,
            testing::TempDir() +
                "config_test_range.yaml:3: mapping.resolution: 0 is out of range [0.005, 1] (m)");
  e = errorOf("range_int", "mapping:\n  k_merge: 0\n");
  EXPECT_NE(e.find(":2: mapping.k_merge: 0 is out of range [1, 1000]"), std::string::npos) << e;
  e = errorOf("range_huge", "mapping:\n  n_sample: 99999999999999999999999\n");
  EXPECT_NE(e.find(":2: mapping.n_sample: 99999999999999999999999 is out of range"),
            std::string::npos)
      << e;
  e = errorOf("range_neg", "service:\n  drain_timeout_s: -1e-3\n");
  EXPECT_NE(e.find(":2: service.drain_timeout_s: -1e-3 is out of range [0, 600] (s)"),
            std::string::npos)
      << e;
  e = errorOf("choice", "logging:\n  file: \"\"\n  level: verbose\n");
  EXPECT_NE(e.find(":3: logging.level: \"verbose\" is not one of trace, debug, info, warn, error"),
            std::string::npos)
      << e;
  e = errorOf("choice2", "detection:\n  detector: KNN\n");
  EXPECT_NE(e.find(":2: detection.detector: \"KNN\" is not one of visibility, knn"),
            std::string::npos)
      << e;
}

TEST(ConfigErrors, YamlSyntaxErrorNamesTheLine) {
  std::string e = errorOf("syntax", "mapping:\n  resolution: 0.05\n  k_merge: [3\n\nlcm: {}\n");
  EXPECT_NE(e.find("config_test_syntax.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("YAML syntax error"), std::string::npos) << e;
  e = errorOf("syntax_indent", "mapping:\n  resolution: 0.05\n    k_merge: 3\n");
  EXPECT_NE(e.find("config_test_syntax_indent.yaml:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("YAML syntax error"), std::string::npos) << e;
  e = errorOf("syntax_tab", "mapping:\n\tresolution: 0.05\n");
  EXPECT_NE(e.find("config_test_syntax_tab.yaml:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("YAML forbids tabs"), std::string::npos) << e;
  EXPECT_EQ(errorOf("syntax_plain", "mapping: [3\n").find("tabs"), std::string::npos);
}

TEST(ConfigErrors, WholeFileProblems) {
  std::string e = errorOf("scalar_doc", "just words\n");
  EXPECT_NE(e.find("config_test_scalar_doc.yaml:1: expected a mapping of the sections mapping, "
                   "detection, lcm, service, state, logging"),
            std::string::npos)
      << e;
  e = errorOf("two_docs", "mapping: {}\n---\nlcm: {}\n");
  EXPECT_NE(e.find("config_test_two_docs.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("more than one YAML document"), std::string::npos) << e;
  // yaml-cpp's LoadAll never returned on this (empty documents until memory ran out).
  e = errorOf("lone_comma", ",");
  EXPECT_NE(e.find("config_test_lone_comma.yaml"), std::string::npos) << e;
  e = errorOf("dup", "mapping:\n  k_merge: 3\n  k_merge: 4\n");
  EXPECT_NE(e.find(":3: mapping.k_merge: duplicate key (first given at "), std::string::npos) << e;
  try {
    loadAppConfig("/nonexistent/changemond.yaml");
    FAIL() << "no error for a missing file";
  } catch (const ConfigError& err) {
    EXPECT_NE(std::string(err.what()).find("/nonexistent/changemond.yaml: cannot read"),
              std::string::npos)
        << err.what();
  }
  EXPECT_NE(errorOf("", "", {}).find("(no error)"), std::string::npos);
  try {
    loadAppConfig(testing::TempDir());
    FAIL() << "no error for a directory";
  } catch (const ConfigError& err) {
    EXPECT_NE(std::string(err.what()).find("it is a directory"), std::string::npos) << err.what();
  }
}

TEST(ConfigErrors, AllProblemsAreReportedInFileOrder) {
  std::string e = errorOf("several",
                          "logging:\n"            // 1
                          "  level: loud\n"       // 2
                          "mapping:\n"            // 3
                          "  k_merge: -1\n"       // 4
                          "  bogus: 1\n"          // 5
                          "  n_sample: lots\n");  // 6
  std::vector<size_t> at = {e.find(":2: logging.level"), e.find(":4: mapping.k_merge"),
                            e.find(":5: mapping.bogus"), e.find(":6: mapping.n_sample")};
  for (size_t k = 0; k < at.size(); ++k) {
    ASSERT_NE(at[k], std::string::npos) << k << ": " << e;
    if (k) {
      EXPECT_LT(at[k - 1], at[k]) << e;
    }
  }
  EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 3) << e;
}

TEST(ConfigSet, OverridesDefaultsAndTheFile) {
  std::string file = writeConfig("set_base", "mapping:\n  resolution: 0.04\n  k_merge: 7\n");
  AppConfig c = loadAppConfig(
      file, {"mapping.resolution=0.05", "detection.detector=knn", "logging.event_lines=false",
             "mapping.n_sample = 0", "lcm.output_url=udpm://239.255.76.67:7668?ttl=1"});
  EXPECT_DOUBLE_EQ(c.mapping.resolution, 0.05);
  EXPECT_EQ(c.mapping.k_merge, 7);  // from the file, untouched by --set
  EXPECT_EQ(c.mapping.n_sample, 0);
  EXPECT_EQ(c.detection.detector, "knn");
  EXPECT_FALSE(c.logging.event_lines);
  EXPECT_EQ(c.lcm.output_url, "udpm://239.255.76.67:7668?ttl=1");
  // Later --set wins.
  EXPECT_EQ(loadAppConfig("", {"mapping.k_merge=3", "mapping.k_merge=4"}).mapping.k_merge, 4);
  // Empty value for a string.
  EXPECT_EQ(loadAppConfig("", {"logging.file=/tmp/x.log", "logging.file="}).logging.file, "");
}

TEST(ConfigSet, SetsAList) {
  AppConfig c = loadAppConfig("", {"mapping.monitored_categories=[book, cup, cell phone]"});
  EXPECT_EQ(c.mapping.monitored_categories,
            (std::vector<std::string>{"book", "cup", "cell phone"}));
  EXPECT_TRUE(
      loadAppConfig("", {"mapping.monitored_categories=[]"}).mapping.monitored_categories.empty());
  // A whole section as a flow mapping.
  c = loadAppConfig("", {"service={queue_capacity: 16, status_period_s: 0.5}"});
  EXPECT_EQ(c.service.queue_capacity, 16);
  EXPECT_DOUBLE_EQ(c.service.status_period_s, 0.5);
}

TEST(ConfigSet, ErrorsNameTheSetAndTheKey) {
  EXPECT_EQ(errorOfSets({"mapping.resolution=0"}),
            "--set mapping.resolution: 0 is out of range [0.005, 1] (m)");
  EXPECT_EQ(errorOfSets({"mapping.resolutoin=0.05"}),
            "--set mapping.resolutoin: unknown key (did you mean mapping.resolution?)");
  EXPECT_EQ(errorOfSets({"mapping.n_sample=many"}),
            "--set mapping.n_sample: expected an integer, got \"many\"");
  EXPECT_EQ(errorOfSets({"mapping=3"}),
            "--set mapping: expected a section (a mapping of keys), got \"3\"");
  EXPECT_EQ(errorOfSets({"logging.level=loud"}),
            "--set logging.level: \"loud\" is not one of trace, debug, info, warn, error");
  EXPECT_NE(errorOfSets({"mapping.resolution"})
                .find("--set mapping.resolution: expected "
                      "key.path=value"),
            std::string::npos);
  EXPECT_NE(errorOfSets({"mapping..resolution=1"}).find("--set mapping..resolution: empty key"),
            std::string::npos);
  std::string e = errorOfSets({"mapping.monitored_categories=[book"});
  EXPECT_NE(e.find("--set mapping.monitored_categories: cannot read the value \"[book\""),
            std::string::npos)
      << e;
  // A file problem and a --set problem are both reported, the file's first.
  e = errorOf("set_and_file", "mapping:\n  k_merge: 0\n", {"state.keep_generations=0"});
  EXPECT_NE(e.find(":2: mapping.k_merge: 0 is out of range"), std::string::npos) << e;
  EXPECT_NE(e.find("\n--set state.keep_generations: 0 is out of range [1, 100]"), std::string::npos)
      << e;
}

TEST(ConfigRelations, RangeLimitsNameBothKeys) {
  std::string e = errorOf("ranges", "mapping:\n  min_range: 0.5\n  max_range: 0.4\n");
  EXPECT_NE(e.find(":3: mapping.max_range: 0.4 m must be greater than mapping.min_range, which is "
                   "0.5 m ("),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("config_test_ranges.yaml:2)"), std::string::npos) << e;
  e = errorOfSets({"mapping.max_range=0.05"});
  EXPECT_EQ(e,
            "--set mapping.max_range: 0.05 m must be greater than mapping.min_range, which is 0.1 "
            "m (default)");
  e = errorOf("ranges_set", "mapping:\n  max_range: 2\n", {"mapping.min_range=3"});
  EXPECT_NE(
      e.find("--set mapping.min_range: 3 m must be less than mapping.max_range, which is 2 m"),
      std::string::npos)
      << e;
  // Equal is not less.
  EXPECT_NE(errorOfSets({"mapping.min_range=5"}).find("mapping.min_range"), std::string::npos);
}

TEST(ConfigRelations, ChannelsAndUrls) {
  std::string e = errorOfSets({"lcm.status_channel=CHANGEMON_EVENTS"});
  EXPECT_NE(e.find("--set lcm.status_channel: \"CHANGEMON_EVENTS\" is also lcm.events_channel"),
            std::string::npos)
      << e;
  e = errorOf("empty_channel", "lcm:\n  query_channel: \"\"\n");
  EXPECT_NE(e.find(":2: lcm.query_channel: must not be empty"), std::string::npos) << e;
  e = errorOfSets({"lcm.input_url=239.255.76.67"});
  EXPECT_NE(e.find("--set lcm.input_url: \"239.255.76.67\" is not an LCM URL"), std::string::npos)
      << e;
  // Input and output may be the same URL (the default group) and a file log is fine.
  EXPECT_NO_THROW(
      loadAppConfig("", {"lcm.input_url=file:///tmp/a.lcmlog?mode=r", "lcm.output_url=memq://"}));
}

TEST(ConfigPrint, ReloadsToTheSameConfigForEveryKey) {
  AppConfig changed;
  Mutator mutator;
  changed.visit(mutator);
  const auto defaults = flatten(AppConfig{}), expected = flatten(changed);
  ASSERT_EQ(expected.size(), configKeyPaths().size() - 6);  // every field, no sections
  for (const auto& [path, value] : expected)
    EXPECT_NE(value, defaults.at(path)) << path << " was not changed by the test";
  const std::string printed = printConfig(changed);
  AppConfig reloaded;
  ASSERT_NO_THROW(reloaded = loadAppConfig(writeConfig("reprint", printed))) << printed;
  EXPECT_EQ(flatten(reloaded), expected) << printed;
  EXPECT_EQ(printConfig(reloaded), printed);
}

TEST(ConfigPrint, KeyPathsListEveryFieldOnce) {
  auto paths = configKeyPaths();
  std::sort(paths.begin(), paths.end());
  EXPECT_EQ(std::adjacent_find(paths.begin(), paths.end()), paths.end());
  for (const char* p :
       {"mapping", "mapping.n_sample", "detection.r_change", "lcm.input_url", "lcm.query_channel",
        "service.queue_capacity", "state.keep_generations", "logging.event_lines"})
    EXPECT_TRUE(std::binary_search(paths.begin(), paths.end(), p)) << p;
}

}  // namespace
}  // namespace changemon
