// `changemon validate FILE.lcmlog`: runs every frame of a log through the daemon's own decoding
// (wire check, LCM decode, RawFrame conversion, FrameDecoder) and summarises what would be
// rejected and why, so a rig's output can be checked before it feeds a daemon.
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "daemon/cli/command.h"
#include "daemon/lcm/frame_message.h"
#include "daemon/lcm/frame_wire_check.h"
#include "daemon/lcm/lcm_log.h"
#include "daemon/util/arg_parser.h"
#include "mapping/core/frame_decoder.h"
#include "mapping/io/json_writer.h"

namespace changemon::cli {
namespace {

constexpr const char* kProgram = "changemon validate";
// Messages on the frames channel that are no rgbd_frame_t (another type) or are truncated.
constexpr const char* kUndecodable = "undecodable_message";

struct ReasonTally {
  std::string name;
  int64_t count = 0;
  std::string example;  // the first occurrence: which message, and the decoder's detail
};

struct Summary {
  std::string file, channel;
  int64_t frames = 0;  // messages on the channel, decodable or not
  int64_t accepted = 0;
  int64_t rejected = 0;
  int64_t invalid_depth_pixels = 0;  // summed over accepted frames
  int64_t unknown_label_pixels = 0;  // summed over accepted frames
  std::map<std::string, int64_t> other_channels;
  std::vector<ReasonTally> reasons;  // undecodable_message, then RejectReason's order

  int64_t otherChannelMessages() const {
    int64_t n = 0;
    for (const auto& [name, count] : other_channels) n += count;
    return n;
  }
};

void tally(ReasonTally* reason, const std::string& example) {
  if (reason->count++ == 0) reason->example = example;
}

Summary validateLog(const std::string& path, const std::string& channel) {
  Summary s;
  s.file = path;
  s.channel = channel;
  s.reasons.push_back({kUndecodable, 0, ""});
  for (int i = 0; i < static_cast<int>(RejectReason::kCount); ++i)
    s.reasons.push_back({rejectReasonName(static_cast<RejectReason>(i)), 0, ""});

  LcmLogReader reader(path);
  FrameDecoder decoder;
  int64_t index = 0;  // 1-based position of the message in the log
  while (auto message = reader.next()) {
    ++index;
    if (message->channel != channel) {
      ++s.other_channels[message->channel];
      continue;
    }
    ++s.frames;
    rgbd_frame_t msg;
    std::string problem;
    if (!decodeFrameMessage(message->data, &msg, &problem)) {
      ++s.rejected;
      tally(&s.reasons[0], "message " + std::to_string(index) + ": " + problem);
      continue;
    }
    DecodeResult result = decoder.decode(toRawFrame(msg));
    if (!result.ok()) {
      ++s.rejected;
      tally(&s.reasons[1 + static_cast<int>(result.reason)],
            "message " + std::to_string(index) + " (rig '" + msg.rig_id + "' seq " +
                std::to_string(msg.seq) + "): " + result.detail);
      continue;
    }
    ++s.accepted;
    s.invalid_depth_pixels += result.frame->invalid_depth_pixels;
    s.unknown_label_pixels += result.frame->unknown_label_pixels;
  }
  return s;
}

std::string toJson(const Summary& s) {
  JsonWriter j(true);
  j.beginObject();
  j.field("file", s.file);
  j.field("channel", s.channel);
  j.field("frames", s.frames);
  j.field("accepted", s.accepted);
  j.field("rejected", s.rejected);
  j.field("invalid_depth_pixels", s.invalid_depth_pixels);
  j.field("unknown_label_pixels", s.unknown_label_pixels);
  j.field("other_channel_messages", s.otherChannelMessages());
  j.key("other_channels").beginObject();
  for (const auto& [name, count] : s.other_channels) j.field(name, count);
  j.endObject();
  j.key("reject_reasons").beginObject();  // every reason, zeros included, for a stable shape
  for (const auto& r : s.reasons) {
    j.key(r.name).beginObject();
    j.field("count", r.count);
    j.field("example", r.example);
    j.endObject();
  }
  j.endObject();
  j.endObject();
  return j.str() + "\n";
}

void printTable(const Summary& s) {
  std::printf("%s: channel %s\n", s.file.c_str(), s.channel.c_str());
  if (s.rejected > 0) {
    std::printf("\n%-26s %8s  %s\n", "reason", "count", "first example");
    for (const auto& r : s.reasons)
      if (r.count > 0)
        std::printf("%-26s %8lld  %s\n", r.name.c_str(), static_cast<long long>(r.count),
                    r.example.c_str());
    std::printf("\n");
  }
  std::printf("frames                     %8lld\n", static_cast<long long>(s.frames));
  std::printf("accepted                   %8lld\n", static_cast<long long>(s.accepted));
  std::printf("rejected                   %8lld\n", static_cast<long long>(s.rejected));
  std::printf("invalid depth pixels       %8lld  (in accepted frames)\n",
              static_cast<long long>(s.invalid_depth_pixels));
  std::printf("unknown label pixels       %8lld  (in accepted frames)\n",
              static_cast<long long>(s.unknown_label_pixels));
  std::printf("messages on other channels %8lld\n",
              static_cast<long long>(s.otherChannelMessages()));
  if (s.frames == 0) {
    // The likeliest cause is a wrong --channel: say which channels the log does have.
    std::string seen;
    for (const auto& [name, count] : s.other_channels)
      seen += (seen.empty() ? "" : ", ") + name + " (" + std::to_string(count) + ")";
    std::printf("no messages on channel %s; the log has: %s\n", s.channel.c_str(),
                seen.empty() ? "nothing" : seen.c_str());
  }
}

int runValidate(int argc, char** argv) {
  std::string file, channel = "CHANGEMON_FRAMES";
  bool json = false;
  ArgParser args(kProgram,
                 "Decodes every frame of an LCM log as the daemon would and prints how many were "
                 "rejected, per reason.\nExit status: 0 all frames valid, 1 some rejected, 2 "
                 "usage or file error.");
  args.positional("FILE.lcmlog", "LCM log to check", &file);
  args.option("channel", "NAME", "channel of the frames (default CHANGEMON_FRAMES)", &channel);
  args.flag("json", "print the summary as one JSON object", &json);
  if (auto code = args.parse(argc, argv)) return *code;

  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) {
    std::fprintf(stderr, "%s: %s: no such file\n", kProgram, file.c_str());
    return 2;
  }
  if (std::filesystem::is_directory(file, ec)) {
    std::fprintf(stderr, "%s: %s is a directory, not an LCM log\n", kProgram, file.c_str());
    return 2;
  }
  Summary summary;
  try {
    summary = validateLog(file, channel);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
    return 2;
  }
  if (summary.frames == 0 && summary.other_channels.empty()) {
    std::fprintf(stderr, "%s: %s holds no LCM events (empty, or not an LCM log)\n", kProgram,
                 file.c_str());
    return 2;
  }
  if (json)
    std::fputs(toJson(summary).c_str(), stdout);
  else
    printTable(summary);
  return summary.rejected > 0 ? 1 : 0;
}

}  // namespace

CHANGEMON_COMMAND("validate", "decode every frame of an LCM log and summarise rejections",
                  runValidate);

}  // namespace changemon::cli
