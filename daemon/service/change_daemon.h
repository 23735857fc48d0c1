#pragma once
// changemond's service: an LCM receiver thread that only queues frames, a worker thread that
// runs the ChangePipeline, journals every event (fsync) before publishing it, publishes status
// and instance lists, and snapshots the state; sd_notify for systemd throughout.
//
// Delivery: an event is durable in events.jsonl before it is published. After a crash the
// daemon re-publishes journalled events it had not yet marked published (same event_seq), so
// nothing is lost; subscribers drop a repeated event_seq. A change decided again after a restart
// (frames re-read after the snapshot) is recognised by the journal and not announced twice.

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "daemon/config/app_config.h"
#include "daemon/lcm/lcm_types.h"
#include "daemon/service/bounded_queue.h"
#include "daemon/service/latency_window.h"
#include "daemon/service/rate_limited_log.h"
#include "daemon/service/systemd_notify.h"
#include "detection/change_pipeline.h"
#include "detection/io/event_journal.h"
#include "mapping/io/state_store.h"

namespace changemon {

class ChangeDaemon {
 public:
  explicit ChangeDaemon(AppConfig config);
  ~ChangeDaemon();

  // Loads the state, opens LCM, runs until requestStop() or the end of a file:// input, then
  // drains the queue (within service.drain_timeout_s), snapshots and returns the exit code.
  int run();
  // Thread-safe; called from the signal thread.
  void requestStop();

 private:
  struct Counters {
    int64_t received = 0, integrated = 0;
    int64_t unsettled = 0;  // integrated while the pass's registration settled (no evidence)
    std::map<std::string, int64_t> rejects;  // reason -> count
  };

  bool loadState();
  bool openLcm();
  void receiverLoop();
  void workerLoop();
  void onFrameMessage(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void onQuery(const lcm::ReceiveBuffer* rbuf, const std::string& channel, const query_t* q);
  void processFrame(const rgbd_frame_t& msg);
  void countReject(const std::string& reason, const std::string& message);
  void logSensorNoise(const SensorNoiseReport& report);
  void announce(ChangeEvent event);
  void publishEvent(const ChangeEvent& event);
  void republishUnpublished();
  void markPublished(int64_t seq);
  void periodic(bool force_snapshot);
  void publishStatus();
  void publishInstances(int64_t request_id);
  bool saveSnapshot();
  status_t makeStatus();
  std::string shortStatus();
  void setStateError(const std::string& error);

  AppConfig config_;
  bool file_input_ = false;
  std::unique_ptr<ChangePipeline> pipeline_;
  std::unique_ptr<StateStore> store_;
  EventJournal journal_;
  std::map<std::string, int64_t> restored_clocks_;  // per rig, the snapshot's newest frame
  // Decisions (decisionKey) in the journal from frames at or after the loaded snapshot's newest
  // frame of their rig: when the input is read again those frames decide them again, and each
  // is then skipped once. The journal's last kind per instance cannot tell them from a new
  // change when an instance was removed and returned again in that stretch.
  std::multiset<std::string> journalled_after_snapshot_;
  int64_t published_seq_ = 0;
  int published_fd_ = -1;

  std::unique_ptr<lcm::LCM> lcm_in_;
  std::unique_ptr<lcm::LCM> lcm_out_owned_;
  lcm::LCM* lcm_out_ = nullptr;
  std::mutex publish_mutex_;

  BoundedQueue<rgbd_frame_t> queue_;
  std::thread receiver_, worker_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> input_ended_{false};
  std::mutex counters_mutex_;
  Counters counters_;
  std::mutex queries_mutex_;
  std::vector<int64_t> pending_queries_;

  SystemdNotifier notifier_;
  RateLimitedLog reject_log_;
  RateLimitedLog state_log_{std::chrono::seconds(30)};
  LatencyWindow latency_;
  int64_t events_published_ = 0;
  int64_t last_save_utime_ = 0;
  std::string state_error_;
  std::chrono::steady_clock::time_point started_, last_status_, last_instances_, last_snapshot_,
      last_watchdog_;
  int64_t frames_at_last_snapshot_ = 0;
};

}  // namespace changemon
