// The one place that decides when and where a render runs (docs/scheduler.md): admission by
// estimated cost, a bounded queue, deadlines, two lanes so that long renders cannot starve short
// ones, and dynamic batching of compatible short requests into one dispatch. It is a
// compute::Renderer in front of a RenderBackend (the worker pool), so the service above it and
// the workers below it do not change.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "compute/renderer.hpp"
#include "server/worker_channel.hpp"

namespace swatchd::server {

// Where batches run: render(batch, deadline) on one of workers() parallel workers.
class RenderBackend {
 public:
  virtual ~RenderBackend() = default;
  virtual api::Expected<compute::RenderResult> render(const compute::RenderBatch& batch,
                                                      Clock::time_point deadline) = 0;
  virtual int workers() const = 0;
};

// What the scheduler reports about each request it answered (for server/metrics: queue depth,
// queue wait and render histograms). Called on a runner thread, outside the scheduler's lock.
struct DispatchReport {
  double queue_ms = 0;   // admitted -> taken by a runner (or expired, or cancelled)
  double render_ms = 0;  // the backend's render of the dispatch it shared
  int requests = 1;      // requests that shared the dispatch (dynamic batching)
  bool ok = true;
};

struct SchedulerConfig {
  double budget_ms = 600000;                            // estimates over it: 422 limit_exceeded
  std::chrono::milliseconds max_deadline{120000};       // queue + render, for any request
  int max_queued = 8;                                   // waiting requests; more: 503 busy
  double short_ms = 250;                                // estimates at or under it: the short lane
  int reserved_short_workers = 1;                       // never taken by long renders (if >= 2)
  std::chrono::microseconds batch_window{2000};         // dynamic batching: longest extra wait
  int max_batch_jobs = 64;                              // dynamic batching: swatches per dispatch
  std::function<void(const DispatchReport&)> observer;  // each dispatched request; may be empty
};

class Scheduler final : public compute::Renderer {
 public:
  Scheduler(RenderBackend& backend, compute::Renderer& info, SchedulerConfig config);
  ~Scheduler() override;  // refuses new work, answers what is queued, joins the runners
  Scheduler(const Scheduler&) = delete;
  Scheduler& operator=(const Scheduler&) = delete;

  // render(batch) = render(batch, now + max_deadline).
  api::Expected<compute::RenderResult> render(const compute::RenderBatch& batch) override;
  // deadline is capped at now + max_deadline.
  api::Expected<compute::RenderResult> render(const compute::RenderBatch& batch,
                                              Clock::time_point deadline) override;
  compute::DeviceInfo device_info() const override { return info_.device_info(); }
  std::vector<std::string> builtin_environments() const override {
    return info_.builtin_environments();
  }

  struct Stats {
    int admitted = 0, refused_cost = 0, refused_full = 0, expired_queued = 0;
    int dispatches = 0, coalesced = 0;  // coalesced: requests that shared another's dispatch
    int queued = 0, running = 0;
  };
  Stats stats() const;
  // Answers every queued request 503 not_ready with `reason` and refuses new ones (what runs
  // is not touched: the backend ends it). For the end of a shutdown's grace period.
  void cancel_queued(const std::string& reason);
  // What runs and waits, estimated, over the workers: the time until the queue is empty.
  double drain_estimate_ms() const;
  const SchedulerConfig& config() const { return config_; }

 private:
  struct Job;
  void run_worker_lane();
  std::vector<std::shared_ptr<Job>> take_work(std::unique_lock<std::mutex>& lock);
  void dispatch(const std::vector<std::shared_ptr<Job>>& group);
  double drain_ms() const;

  RenderBackend& backend_;
  compute::Renderer& info_;
  const SchedulerConfig config_;
  const int workers_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::shared_ptr<Job>> short_queue_, long_queue_;
  int running_short_ = 0, running_long_ = 0;
  double running_ms_ = 0;  // estimates of what runs now
  bool stopping_ = false;
  Stats stats_;
  std::vector<std::thread> runners_;
};

// Can these two batches share one dispatch, every image byte-identical to rendering each alone?
// Same settings and split sum without transmission (whose rough paths are seeded by the job's
// position in the batch), so no pixel depends on its neighbours.
bool batches_compatible(const compute::RenderBatch& a, const compute::RenderBatch& b);
bool batch_coalescible(const compute::RenderBatch& b);

}  // namespace swatchd::server
