// The JSON-lines form of events (every field, every kind, errors naming field / file / line)
// and the change_event_t conversion and LCM-log reading.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "daemon/lcm/event_message.h"
#include "daemon/lcm/lcm_log.h"
#include "detection/io/event_json.h"

namespace changemon {
namespace {

ChangeEvent sampleEvent(ChangeKind kind) {
  ChangeEvent e;
  e.utime = 1700000000123456;
  e.event_seq = 42;
  e.rig_id = "rig \"a\"";  // needs escaping
  e.session_id = "t1";
  e.instance_id = 9000000000;
  e.category = "cell phone";
  e.kind = kind;
  e.confidence = 0.9f;
  e.observed_fraction = 0.123456789f;
  e.contradicted_fraction = 1.0f / 3.0f;
  e.evidence_frames = 17;
  e.voxel_count = 250;
  e.bbox_min = {-1.25, 0.1, 0.7000000000000001};
  e.bbox_max = {-1.0, 0.3, 1e-5 + 0.75};
  e.last_seen_utime = 1699999990000000;
  e.first_evidence_utime = 1700000000000001;
  return e;
}

void expectSameEvent(const ChangeEvent& a, const ChangeEvent& b) {
  EXPECT_EQ(a.utime, b.utime);
  EXPECT_EQ(a.event_seq, b.event_seq);
  EXPECT_EQ(a.rig_id, b.rig_id);
  EXPECT_EQ(a.session_id, b.session_id);
  EXPECT_EQ(a.instance_id, b.instance_id);
  EXPECT_EQ(a.category, b.category);
  EXPECT_EQ(a.kind, b.kind);
  EXPECT_EQ(a.confidence, b.confidence);  // exact: floats must survive bit for bit
  EXPECT_EQ(a.observed_fraction, b.observed_fraction);
  EXPECT_EQ(a.contradicted_fraction, b.contradicted_fraction);
  EXPECT_EQ(a.evidence_frames, b.evidence_frames);
  EXPECT_EQ(a.voxel_count, b.voxel_count);
  EXPECT_EQ(a.bbox_min, b.bbox_min);
  EXPECT_EQ(a.bbox_max, b.bbox_max);
  EXPECT_EQ(a.last_seen_utime, b.last_seen_utime);
  EXPECT_EQ(a.first_evidence_utime, b.first_evidence_utime);
}

std::string errorOfLine(const std::string& line) {
  try {
    eventFromJsonLine(line);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(no error)";
}

// Replaces the first `from` in `s` (which must be there).
std::string replaced(std::string s, const std::string& from, const std::string& to) {
  size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? s : s.replace(at, from.size(), to);
}

TEST(ChangeKind, NamesAndParsesEveryKind) {
  EXPECT_STREQ(changeKindName(ChangeKind::kRemoved), "removed");
  EXPECT_STREQ(changeKindName(ChangeKind::kAdded), "added");
  EXPECT_STREQ(changeKindName(ChangeKind::kReturned), "returned");
  for (ChangeKind k : {ChangeKind::kRemoved, ChangeKind::kAdded, ChangeKind::kReturned})
    EXPECT_EQ(parseChangeKind(changeKindName(k)), k);
  EXPECT_FALSE(parseChangeKind("REMOVED").has_value());
  EXPECT_FALSE(parseChangeKind("").has_value());
}

TEST(EventJson, RoundTripsEveryFieldAndKind) {
  for (ChangeKind k : {ChangeKind::kRemoved, ChangeKind::kAdded, ChangeKind::kReturned}) {
    const ChangeEvent e = sampleEvent(k);
    const std::string line = eventToJsonLine(e);
    EXPECT_EQ(line.find('\n'), std::string::npos);
    EXPECT_NE(line.find(std::string("\"kind\":\"") + changeKindName(k) + "\""), std::string::npos)
        << line;
    expectSameEvent(eventFromJsonLine(line), e);
  }
}

TEST(EventJson, UsesTheMessageFieldNamesAndShortFloats) {
  const std::string line = eventToJsonLine(sampleEvent(ChangeKind::kRemoved));
  for (const char* key :
       {"utime", "event_seq", "rig_id", "session_id", "instance_id", "category", "kind",
        "confidence", "observed_fraction", "contradicted_fraction", "evidence_frames",
        "voxel_count", "bbox_min", "bbox_max", "last_seen_utime", "first_evidence_utime"})
    EXPECT_NE(line.find(std::string("\"") + key + "\":"), std::string::npos) << key;
  EXPECT_NE(line.find("\"confidence\":0.9,"), std::string::npos) << line;
  EXPECT_NE(line.find("\"utime\":1700000000123456,"), std::string::npos) << line;
}

TEST(EventJson, ErrorsNameTheField) {
  const std::string line = eventToJsonLine(sampleEvent(ChangeKind::kAdded));
  std::string e = errorOfLine(replaced(line, "\"kind\":\"added\"", "\"kind\":\"moved\""));
  EXPECT_NE(e.find("kind: expected removed, added or returned, got 'moved'"), std::string::npos)
      << e;
  e = errorOfLine(replaced(line, "\"bbox_min\":[-1.25,", "\"bbox_min\":["));
  EXPECT_NE(e.find("bbox_min: expected 3 numbers"), std::string::npos) << e;
  e = errorOfLine(replaced(line, "\"utime\":1700000000123456,", ""));
  EXPECT_NE(e.find("utime: missing"), std::string::npos) << e;
  e = errorOfLine(replaced(line, "\"event_seq\":42", "\"event_seq\":\"42\""));
  EXPECT_NE(e.find("event_seq: expected an integer"), std::string::npos) << e;
  e = errorOfLine(replaced(line, "\"confidence\":0.9", "\"confidence\":1.5"));
  EXPECT_NE(e.find("confidence: expected a value in [0, 1]"), std::string::npos) << e;
  e = errorOfLine(replaced(line, "\"voxel_count\":250", "\"voxel_count\":-1"));
  EXPECT_NE(e.find("voxel_count: negative"), std::string::npos) << e;
  e = errorOfLine(replaced(line, "\"session_id\":\"t1\"", "\"session_id\":1"));
  EXPECT_NE(e.find("session_id: expected a string"), std::string::npos) << e;
  e = errorOfLine(replaced(line, "\"bbox_max\":[-1,", "\"bbox_max\":[-2,"));
  EXPECT_NE(e.find("bbox_min: exceeds bbox_max"), std::string::npos) << e;
  e = errorOfLine("[1, 2, 3]");
  EXPECT_NE(e.find("expected an object"), std::string::npos) << e;
  e = errorOfLine("{\"utime\": 1");
  EXPECT_NE(e.find("not valid JSON"), std::string::npos) << e;
}

TEST(EventJson, ReadsJsonlSkippingBlankLinesAndNamesFileAndLine) {
  const std::string path = ::testing::TempDir() + "events_test.jsonl";
  {
    std::ofstream out(path);
    out << eventToJsonLine(sampleEvent(ChangeKind::kRemoved)) << "\n\n  \n"
        << eventToJsonLine(sampleEvent(ChangeKind::kReturned)) << "\n";
  }
  std::vector<ChangeEvent> events = readEventsJsonl(path);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].kind, ChangeKind::kRemoved);
  EXPECT_EQ(events[1].kind, ChangeKind::kReturned);

  {
    std::ofstream out(path, std::ios::app);
    out << "\n"
        << replaced(eventToJsonLine(sampleEvent(ChangeKind::kAdded)),
                    "\"category\":", "\"categori\":")
        << "\n";
  }
  try {
    readEventsJsonl(path);
    ADD_FAILURE() << "bad line accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("events_test.jsonl:6: category: missing"),
              std::string::npos)
        << e.what();
  }
  try {
    readEventsJsonl(::testing::TempDir() + "no-such-events.jsonl");
    ADD_FAILURE() << "missing file accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-events.jsonl: cannot open"), std::string::npos);
  }
}

TEST(EventMessage, RoundTripsEveryFieldThroughLcmEncoding) {
  for (ChangeKind k : {ChangeKind::kRemoved, ChangeKind::kAdded, ChangeKind::kReturned}) {
    const ChangeEvent e = sampleEvent(k);
    change_event_t msg = toEventMessage(e);
    EXPECT_EQ(msg.kind, static_cast<int8_t>(k));
    std::vector<uint8_t> buf(msg.getEncodedSize());
    ASSERT_EQ(msg.encode(buf.data(), 0, static_cast<int>(buf.size())),
              static_cast<int>(buf.size()));
    change_event_t back;
    ASSERT_TRUE(decodeMessage(buf, &back));
    expectSameEvent(toChangeEvent(back), e);
  }
  change_event_t bad = toEventMessage(sampleEvent(ChangeKind::kAdded));
  bad.kind = 7;
  EXPECT_THROW(toChangeEvent(bad), std::runtime_error);
}

TEST(EventMessage, ReadsEventsFromAnLcmLogOnItsChannel) {
  const std::string path = ::testing::TempDir() + "events_test.lcmlog";
  {
    LcmLogWriter log(path);
    log.write(1, "CHANGEMON_EVENTS", toEventMessage(sampleEvent(ChangeKind::kRemoved)));
    log.write(2, "OTHER", toEventMessage(sampleEvent(ChangeKind::kAdded)));
    log.write(3, "CHANGEMON_EVENTS", toEventMessage(sampleEvent(ChangeKind::kReturned)));
    log.write(4, "MY_EVENTS", toEventMessage(sampleEvent(ChangeKind::kAdded)));
  }
  std::vector<ChangeEvent> events = readEventsFromLcmLog(path);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].kind, ChangeKind::kRemoved);
  EXPECT_EQ(events[1].kind, ChangeKind::kReturned);
  expectSameEvent(events[1], sampleEvent(ChangeKind::kReturned));
  events = readEventsFromLcmLog(path, "MY_EVENTS");
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, ChangeKind::kAdded);

  {
    LcmLogWriter log(path);
    const uint8_t junk[5] = {1, 2, 3, 4, 5};
    log.write(1, "CHANGEMON_EVENTS", junk, 5);
  }
  try {
    readEventsFromLcmLog(path);
    ADD_FAILURE() << "junk accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("message 0 on CHANGEMON_EVENTS: not a change_event_t"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace changemon
