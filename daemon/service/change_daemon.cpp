#include "daemon/service/change_daemon.h"

#include <fcntl.h>
#include <malloc.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>

#include "daemon/lcm/event_message.h"
#include "daemon/lcm/frame_message.h"
#include "daemon/lcm/frame_wire_check.h"
#include "daemon/lcm/instance_message.h"
#include "daemon/lcm/lcm_url.h"
#include "daemon/lcm/status_text.h"
#include "detection/io/event_json.h"
#include "detection/io/event_text.h"
#include "mapping/io/atomic_file.h"

namespace changemon {
namespace {

using Clock = std::chrono::steady_clock;

int64_t wallMicros() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

double secondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

constexpr const char* kPublishedFile = "events.published";

// Which decision an event is: the same change of the same instance decided at the same frame.
std::string decisionKey(const ChangeEvent& e) {
  return e.rig_id + "/" + std::to_string(e.instance_id) + "/" + changeKindName(e.kind) + "@" +
         std::to_string(e.utime);
}

}  // namespace

ChangeDaemon::ChangeDaemon(AppConfig config)
    : config_(std::move(config)), queue_(static_cast<size_t>(config_.service.queue_capacity)) {
  file_input_ = config_.lcm.input_url.rfind("file://", 0) == 0;
  started_ = last_status_ = last_instances_ = last_snapshot_ = last_watchdog_ = Clock::now();
}

ChangeDaemon::~ChangeDaemon() {
  requestStop();
  queue_.close();
  if (receiver_.joinable()) receiver_.join();
  if (worker_.joinable()) worker_.join();
  if (published_fd_ >= 0) ::close(published_fd_);
}

void ChangeDaemon::requestStop() { stop_ = true; }

void ChangeDaemon::setStateError(const std::string& error) {
  if (error.empty() && !state_error_.empty())
    spdlog::warn("state directory usable again (the last problem was: {})", state_error_);
  state_error_ = error;
  // Error level and upper case: an operator must notice that nothing new is being stored.
  if (!error.empty())
    state_log_.error("state", "STATE DIRECTORY PROBLEM: " + error +
                                  "; still detecting and publishing, retrying");
}

// --- start-up ---------------------------------------------------------------------------------

bool ChangeDaemon::loadState() {
  const std::string& dir = config_.state.directory;
  try {
    makeDirectories(dir);
  } catch (const std::exception& e) {
    setStateError(e.what());
  }
  store_ = std::make_unique<StateStore>(dir, config_.state.keep_generations);
  LoadResult loaded = store_->loadNewestValid();
  for (const auto& problem : loaded.problems) spdlog::error("state: {}", problem);
  StateMeta meta;
  if (loaded.loaded) {
    try {
      pipeline_ =
          std::make_unique<ChangePipeline>(config_.mapping, config_.detection, loaded.snapshot);
      meta = loaded.snapshot.meta;
      restored_clocks_ = pipeline_->decoder().rigClocks();
      spdlog::info("state: loaded {} (generation {}, {} instances, next id {})", loaded.path,
                   loaded.generation, pipeline_->instances(false).size(), meta.next_instance_id);
    } catch (const std::exception& e) {
      // Refuse to start on a map we cannot use: starting empty would reuse instance ids.
      spdlog::critical("state: {} cannot be used: {}", loaded.path, e.what());
      return false;
    }
  } else {
    pipeline_ = std::make_unique<ChangePipeline>(config_.mapping, config_.detection);
    spdlog::info("state: none in {}, starting an empty map", dir);
  }

  try {
    JournalOpenReport report = journal_.open(dir);
    for (const auto& problem : report.problems) spdlog::warn("journal: {}", problem);
    journal_.raiseSequenceFloor(meta.last_event_seq);
    spdlog::info("journal: {} holds {} events, last event_seq {}", report.path, report.events,
                 journal_.lastEventSeq());
  } catch (const std::exception& e) {
    setStateError(std::string("event journal: ") + e.what());
  }
  // Journalled events decided at or after the snapshot's newest frame of their rig: reading
  // those frames again decides them again. (Not "after the snapshot's last_event_seq": a run
  // that has not caught up with the journal yet saves snapshots whose journal already holds
  // the events of frames it has still to integrate.)
  if (journal_.isOpen() && journal_.lastEventSeq() > 0) {
    try {
      for (const ChangeEvent& e : readEventsJsonl(journal_.path())) {
        auto clock = restored_clocks_.find(e.rig_id);
        if (clock == restored_clocks_.end() || e.utime >= clock->second)
          journalled_after_snapshot_.insert(decisionKey(e));
      }
      if (!journalled_after_snapshot_.empty())
        spdlog::info(
            "journal: {} events are from frames after the snapshot; decided again, they are not "
            "announced twice",
            journalled_after_snapshot_.size());
    } catch (const std::exception& e) {
      spdlog::error("journal: cannot re-read the events after the snapshot: {}", e.what());
    }
  }
  // The publication mark: event_seq of the last event handed to LCM.
  std::string published_path = dir + "/" + kPublishedFile;
  published_fd_ = ::open(published_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0600);
  if (published_fd_ >= 0) {
    char buf[32] = {0};
    if (::pread(published_fd_, buf, sizeof buf - 1, 0) > 0) published_seq_ = std::atoll(buf);
  } else {
    setStateError(published_path + ": " + std::strerror(errno));
  }
  return true;
}

bool ChangeDaemon::openLcm() {
  try {
    lcm_in_ = changemon::openLcm(config_.lcm.input_url);
    if (config_.lcm.output_url == config_.lcm.input_url) {
      lcm_out_ = lcm_in_.get();  // memq:// only connects subscribers of the same object
    } else {
      lcm_out_owned_ = changemon::openLcm(config_.lcm.output_url);
      lcm_out_ = lcm_out_owned_.get();
    }
  } catch (const std::exception& e) {
    spdlog::critical("lcm: {}", e.what());
    return false;
  }
  lcm_in_->subscribeFunction(
      config_.lcm.frames_channel,
      +[](const lcm::ReceiveBuffer* rbuf, const std::string& channel, ChangeDaemon* self) {
        self->onFrameMessage(rbuf, channel);
      },
      this);
  lcm::LCM* query_lcm = lcm_out_;  // queries arrive where results are published
  query_lcm->subscribe(config_.lcm.query_channel, &ChangeDaemon::onQuery, this);
  return true;
}

// --- receiver thread: never blocks on work ------------------------------------------------------

void ChangeDaemon::onFrameMessage(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  {
    std::lock_guard<std::mutex> lock(counters_mutex_);
    ++counters_.received;
  }
  rgbd_frame_t msg;
  std::string problem;
  std::vector<uint8_t> data(static_cast<const uint8_t*>(rbuf->data),
                            static_cast<const uint8_t*>(rbuf->data) + rbuf->data_size);
  if (!decodeFrameMessage(data, &msg, &problem)) {
    bool other_type = problem.find("fingerprint") != std::string::npos;
    countReject(other_type ? "unknown_message_type" : "malformed_message",
                "frame channel " + config_.lcm.frames_channel + ": " + problem);
    return;
  }
  if (file_input_) {
    // A log is not a live sensor: wait for room instead of dropping. Stopped while waiting, the
    // frame is left out, not an older one (a full queue drops its oldest): it is newer than all
    // the run integrates, so the next run reads it again, where a dropped older one would be
    // behind the saved state's newest frame and lost.
    while (!queue_.waitForRoom(std::chrono::milliseconds(100)))
      if (stop_) return;
  }
  queue_.push(std::move(msg));
}

void ChangeDaemon::onQuery(const lcm::ReceiveBuffer*, const std::string&, const query_t* q) {
  std::lock_guard<std::mutex> lock(queries_mutex_);
  pending_queries_.push_back(q->request_id);
}

void ChangeDaemon::receiverLoop() {
  while (!stop_) {
    int r = lcm_in_->handleTimeout(100);
    if (r < 0) {
      if (file_input_) {  // handle() returns -1 forever at the end of a log
        spdlog::info("lcm: end of the input log");
        input_ended_ = true;
        return;
      }
      spdlog::error("lcm: receive failed; retrying");
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
}

// --- worker thread ------------------------------------------------------------------------------

void ChangeDaemon::countReject(const std::string& reason, const std::string& message) {
  {
    std::lock_guard<std::mutex> lock(counters_mutex_);
    ++counters_.rejects[reason];
  }
  reject_log_.warn(reason, "rejected frame: " + reason + ": " + message);
}

void ChangeDaemon::processFrame(const rgbd_frame_t& msg) {
  RawFrame raw = toRawFrame(msg);
  auto clock = restored_clocks_.find(raw.rig_id);
  if (clock != restored_clocks_.end() && raw.utime <= clock->second) {
    // Already in the restored map (an input log read again after a restart).
    std::lock_guard<std::mutex> lock(counters_mutex_);
    ++counters_.rejects["already_integrated"];
    return;
  }
  FrameOutcome outcome = pipeline_->process(raw);
  if (!outcome.accepted) {
    countReject(rejectReasonName(outcome.reason),
                "rig " + raw.rig_id + " seq " + std::to_string(raw.seq) + ": " + outcome.detail);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(counters_mutex_);
    ++counters_.integrated;
    if (outcome.unsettled) ++counters_.unsettled;
  }
  latency_.add(static_cast<double>(outcome.timing.total_us) / 1000.0);
  if (auto noise = pipeline_->takeSensorNoiseReport()) logSensorNoise(*noise);
  for (ChangeEvent& event : outcome.events) announce(std::move(event));
}

void ChangeDaemon::logSensorNoise(const SensorNoiseReport& r) {
  const std::string text = fmt::format(
      "sensor: rig {} session {}: depth noise sigma(d) = {:.2f} mm + {:.2f} mm/m^2 d^2 over {} "
      "planar tiles in {} sampled frames, {:.2f} times the configured sigma at 2 m ({:.2f} mm + "
      "{:.2f} mm/m^2)",
      r.rig_id, r.session_id, 1000 * r.measured.base_m, 1000 * r.measured.quadratic, r.tiles,
      r.frames_sampled, r.ratio_at_2m, 1000 * r.configured_base, 1000 * r.configured_quadratic);
  if (r.mismatch)
    spdlog::warn("{}; set detection.depth_noise_base: {:.5f} and depth_noise_quadratic: {:.5f}",
                 text, r.measured.base_m, r.measured.quadratic);
  else
    spdlog::info("{}", text);
}

void ChangeDaemon::announce(ChangeEvent event) {
  if (auto it = journalled_after_snapshot_.find(decisionKey(event));
      it != journalled_after_snapshot_.end()) {
    journalled_after_snapshot_.erase(it);
    spdlog::debug("instance {} {} decided again from frames after the snapshot; already announced",
                  event.instance_id, changeKindName(event.kind));
    return;
  }
  if (journal_.isOpen() && journal_.isDuplicate(event)) {
    spdlog::debug("instance {} {} decided again after a restart; already announced",
                  event.instance_id, changeKindName(event.kind));
    return;
  }
  if (!journal_.isOpen()) {
    // Retry opening (the state directory may have come back); numbering needs the journal.
    try {
      journal_.open(config_.state.directory);
      journal_.raiseSequenceFloor(published_seq_);
    } catch (const std::exception& e) {
      setStateError(std::string("event journal: ") + e.what());
    }
  }
  if (journal_.isOpen()) {
    AppendResult r = journal_.append(event);
    if (!r.durable)
      setStateError(r.error + " (" + std::to_string(r.pending) + " events pending)");
    else if (state_error_.rfind("event journal", 0) == 0 ||
             state_error_.find("pending") != std::string::npos)
      setStateError("");
  } else {
    // No journal at all: still announce, numbered after the last published one.
    event.event_seq = std::max(published_seq_, events_published_) + 1;
  }
  publishEvent(event);
}

void ChangeDaemon::publishEvent(const ChangeEvent& event) {
  change_event_t msg = toEventMessage(event);
  {
    std::lock_guard<std::mutex> lock(publish_mutex_);
    lcm_out_->publish(config_.lcm.events_channel, &msg);
  }
  ++events_published_;
  markPublished(event.event_seq);
  if (config_.logging.event_lines) spdlog::info("{}", formatEventLine(event));
}

void ChangeDaemon::markPublished(int64_t seq) {
  published_seq_ = std::max(published_seq_, seq);
  if (published_fd_ < 0) return;
  // One small fixed-size pwrite: a kill cannot tear it, and losing it in a power cut only means
  // re-publishing (same event_seq).
  char buf[24];
  std::snprintf(buf, sizeof buf, "%020lld\n", static_cast<long long>(published_seq_));
  if (::pwrite(published_fd_, buf, 21, 0) != 21)
    state_log_.warn("published", std::string(kPublishedFile) + ": " + std::strerror(errno));
}

void ChangeDaemon::republishUnpublished() {
  if (!journal_.isOpen() || journal_.lastEventSeq() <= published_seq_) return;
  std::vector<ChangeEvent> events;
  try {
    events = readEventsJsonl(journal_.path());
  } catch (const std::exception& e) {
    spdlog::error("journal: cannot re-read for re-publishing: {}", e.what());
    return;
  }
  for (const ChangeEvent& e : events) {
    if (e.event_seq <= published_seq_) continue;
    spdlog::info("re-publishing event #{} journalled before the last stop", e.event_seq);
    publishEvent(e);
  }
}

void ChangeDaemon::workerLoop() {
  auto drain_deadline = Clock::time_point::max();
  while (true) {
    auto item = queue_.pop(std::chrono::milliseconds(50));
    if (item) processFrame(*item);
    if (stop_ && drain_deadline == Clock::time_point::max())
      drain_deadline =
          Clock::now() +
          std::chrono::milliseconds(static_cast<int64_t>(config_.service.drain_timeout_s * 1000));
    bool empty = queue_.size() == 0;
    if ((stop_ || input_ended_) && empty && !item) break;
    if (stop_ && Clock::now() >= drain_deadline) {
      spdlog::warn("shutdown: {} frames left undrained after {} s", queue_.size(),
                   config_.service.drain_timeout_s);
      break;
    }
    periodic(false);
  }
  // Only the end of the input ends the pass: the visits still going on are decided then (parts
  // of instances, the k-NN classifier's session end). A stop is not the end of a pass; what is
  // pending stays in the snapshot, and the next run decides it when an uninterrupted run would.
  if (input_ended_ && config_.service.input_end_ends_pass)
    for (ChangeEvent& event : pipeline_->finish()) announce(std::move(event));
}

void ChangeDaemon::periodic(bool force_snapshot) {
  // Watchdog only from here: a worker stuck in a frame stops it, and systemd restarts us.
  if (notifier_.watchdogInterval().count() > 0 &&
      Clock::now() - last_watchdog_ >= notifier_.watchdogInterval()) {
    notifier_.watchdog();
    last_watchdog_ = Clock::now();
  }
  std::vector<int64_t> queries;
  {
    std::lock_guard<std::mutex> lock(queries_mutex_);
    queries.swap(pending_queries_);
  }
  for (int64_t id : queries) publishInstances(id);
  if (secondsSince(last_status_) >= config_.service.status_period_s) {
    publishStatus();
    last_status_ = Clock::now();
  }
  if (secondsSince(last_instances_) >= config_.service.instances_period_s) {
    publishInstances(0);
    last_instances_ = Clock::now();
  }
  if (journal_.isOpen() && journal_.pendingCount() > 0) {
    AppendResult r = journal_.flush();
    if (r.durable) setStateError("");
  }
  bool snapshot_due = secondsSince(last_snapshot_) >= config_.state.snapshot_period_s;
  if (force_snapshot || snapshot_due) {
    int64_t integrated;
    {
      std::lock_guard<std::mutex> lock(counters_mutex_);
      integrated = counters_.integrated;
    }
    if (force_snapshot || integrated != frames_at_last_snapshot_) saveSnapshot();
    last_snapshot_ = Clock::now();
  }
}

bool ChangeDaemon::saveSnapshot() {
  StateMeta meta;
  meta.last_event_seq = journal_.isOpen() ? journal_.lastEventSeq() : published_seq_;
  SaveResult r = store_->save(pipeline_->snapshot(meta));
  // The snapshot's buffers (about 1.3 times the state's size) are free again; glibc keeps freed
  // heap pages resident unless asked, and over weeks of saves interleaved with the map's own
  // allocations that slack only grows. Hand the whole free pages back to the OS.
  malloc_trim(0);
  if (!r.ok) {
    setStateError("snapshot: " + r.error);
    return false;
  }
  last_save_utime_ = wallMicros();
  {
    std::lock_guard<std::mutex> lock(counters_mutex_);
    frames_at_last_snapshot_ = counters_.integrated;
  }
  if (state_error_.rfind("snapshot", 0) == 0) setStateError("");
  spdlog::debug("state: saved {} ({} bytes)", r.path, r.bytes);
  return true;
}

// --- status and instances -----------------------------------------------------------------------

status_t ChangeDaemon::makeStatus() {
  status_t s;
  s.utime = wallMicros();
  {
    std::lock_guard<std::mutex> lock(counters_mutex_);
    s.frames_received = counters_.received;
    s.frames_integrated = counters_.integrated;
    s.frames_unsettled = counters_.unsettled;
    s.frames_rejected = 0;
    for (const auto& [reason, count] : counters_.rejects) {
      s.reject_reasons.push_back(reason);
      s.reject_counts.push_back(count);
      if (reason != "already_integrated") s.frames_rejected += count;
    }
  }
  s.num_reject_reasons = static_cast<int32_t>(s.reject_reasons.size());
  s.frames_dropped = queue_.dropped();
  s.queue_depth = static_cast<int32_t>(queue_.size());
  InstanceCounts c = pipeline_->counts();
  s.instances_tentative = c.tentative;
  s.instances_confirmed = c.confirmed;
  s.instances_removed = c.removed;
  s.events_published = events_published_;
  const LabelledOcTree& tree = pipeline_->map().tree();
  s.map_nodes = static_cast<int64_t>(tree.size());
  // OctoMap's memoryUsage() walks the whole tree (6 % of the worker at one status per second);
  // nodes plus one child pointer per node (the inner nodes' 8-pointer arrays) is the same
  // figure to within the inner/leaf ratio, in O(1).
  s.map_bytes = static_cast<int64_t>(tree.size() * (sizeof(LabelledOcTreeNode) + sizeof(void*)));
  s.integrate_ms_p50 = static_cast<float>(latency_.percentile(0.5));
  s.integrate_ms_p99 = static_cast<float>(latency_.percentile(0.99));
  s.last_frame_utime = pipeline_->lastFrameUtime();
  s.last_save_utime = last_save_utime_;
  s.state_error = state_error_;
  s.uptime_s = secondsSince(started_);
  return s;
}

std::string ChangeDaemon::shortStatus() {
  status_t s = makeStatus();
  char buf[256];
  std::snprintf(buf, sizeof buf, "%lld frames, %d instances, %lld events%s",
                static_cast<long long>(s.frames_integrated), s.instances_confirmed,
                static_cast<long long>(s.events_published),
                s.state_error.empty() ? "" : ", STATE ERROR");
  return buf;
}

void ChangeDaemon::publishStatus() {
  status_t s = makeStatus();
  {
    std::lock_guard<std::mutex> lock(publish_mutex_);
    lcm_out_->publish(config_.lcm.status_channel, &s);
  }
  notifier_.status(shortStatus());
}

void ChangeDaemon::publishInstances(int64_t request_id) {
  instance_list_t list =
      toInstanceListMessage(pipeline_->instances(true), wallMicros(), request_id);
  std::lock_guard<std::mutex> lock(publish_mutex_);
  lcm_out_->publish(config_.lcm.instances_channel, &list);
}

// --- run ----------------------------------------------------------------------------------------

int ChangeDaemon::run() {
  if (!loadState()) return 1;
  if (!openLcm()) return 1;
  republishUnpublished();
  spdlog::info("changemond: listening on {} channel {}, publishing on {}", config_.lcm.input_url,
               config_.lcm.frames_channel, config_.lcm.output_url);
  notifier_.ready(shortStatus());
  worker_ = std::thread([this] { workerLoop(); });
  receiver_ = std::thread([this] { receiverLoop(); });
  // A separate output LCM needs its own handler for queries.
  while (!stop_ && !input_ended_) {
    if (lcm_out_ != lcm_in_.get())
      lcm_out_->handleTimeout(100);
    else
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  notifier_.stopping(shortStatus());
  receiver_.join();
  queue_.close();
  worker_.join();
  periodic(true);  // final status, pending queries, snapshot
  publishStatus();
  journal_.close();
  spdlog::info("changemond: stopped ({})", shortStatus());
  return 0;
}

}  // namespace changemon
