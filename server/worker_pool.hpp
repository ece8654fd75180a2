// Renders in worker processes: a compute::Renderer whose render() sends the batch to an idle
// worker (`swatchd worker`, server/worker_main.hpp) over a socketpair and waits for its reply.
// The HTTP process never creates a Vulkan device; a driver crash, hang or runaway allocation
// costs one worker and the one request it was rendering, never the service.
//
// Each worker slot has a supervisor thread that starts the worker (posix_spawn: no fork of a
// threaded process), waits for its Hello (the device it created), and restarts it whenever it
// dies. A render that outlives its deadline, or a worker whose resident memory passes the
// limit, is ended with SIGKILL (the only signal a hung or stopped process cannot ignore) and
// answered with deadline_exceeded / worker_memory_limit; a worker that dies mid-render is
// answered with worker_crashed. A worker that fails to start is retried with a growing delay.
// Ready = at least one worker holds an initialised device.
#pragma once

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "compute/renderer.hpp"
#include "server/scheduler.hpp"
#include "server/worker_channel.hpp"

namespace swatchd::server {

struct WorkerPoolConfig {
  // argv of a worker, without the "--fd N" the pool appends.
  std::vector<std::string> command{"/proc/self/exe", "worker"};
  int workers = 1;
  std::chrono::milliseconds render_deadline{120000};  // the server's maximum for one render
  std::chrono::milliseconds startup_timeout{60000};   // device, tables, warm-up: spawn to Hello
  std::uint64_t memory_limit_bytes = 0;               // resident memory of one worker; 0 = none
  std::uint64_t max_reply_bytes = std::uint64_t(4) << 30;
  std::chrono::milliseconds restart_backoff_max{30000};  // after repeated start-up failures
  // Set (or replaced) in the workers' environment, e.g. SWATCHD_FAULT in tests.
  std::vector<std::pair<std::string, std::string>> environment;
};

// The default worker count: the CPUs this process may run on (sched_getaffinity), at least 1.
int default_worker_count();

class WorkerPoolRenderer final : public compute::Renderer, public RenderBackend {
 public:
  explicit WorkerPoolRenderer(WorkerPoolConfig config);  // starts the workers, returns at once
  ~WorkerPoolRenderer() override;  // waits for renders in flight, then ends every worker
  WorkerPoolRenderer(const WorkerPoolRenderer&) = delete;
  WorkerPoolRenderer& operator=(const WorkerPoolRenderer&) = delete;

  // render(batch) = render(batch, now + render_deadline).
  api::Expected<compute::RenderResult> render(const compute::RenderBatch& batch) override;
  api::Expected<compute::RenderResult> render(const compute::RenderBatch& batch,
                                              Clock::time_point deadline) override;
  int workers() const override { return std::max(1, config_.workers); }
  // The device of the first worker that started; empty until one has.
  compute::DeviceInfo device_info() const override;
  std::vector<std::string> builtin_environments() const override;

  bool ready() const;
  bool wait_ready(std::chrono::milliseconds timeout) const;
  const WorkerPoolConfig& config() const { return config_; }

  // Ends every worker that is rendering now (SIGKILL); their requests are answered 503
  // not_ready. For the end of a shutdown's grace period. Returns how many were ended.
  int cut_busy(const std::string& reason);

  struct Stats {
    int spawned = 0, crashed = 0, deadline_kills = 0, memory_kills = 0, start_failures = 0;
    int ready = 0, busy = 0;
  };
  Stats stats() const;
  // Pids of the workers that hold a device (idle or busy), for tests that signal them.
  std::vector<int> worker_pids() const;
  std::vector<int> busy_worker_pids() const;

 private:
  struct Slot;
  void supervise(Slot& slot);
  bool start(Slot& slot, std::unique_lock<std::mutex>& lock);
  api::Expected<compute::RenderResult> exchange(Slot& slot, const compute::RenderBatch& batch,
                                                Clock::time_point deadline);
  std::string end_worker(Slot& slot);  // SIGKILL + reap; returns how it ended
  void retire(Slot& slot);             // after end_worker: the supervisor restarts it

  const WorkerPoolConfig config_;
  mutable std::mutex mutex_;
  mutable std::condition_variable cv_;
  std::vector<std::unique_ptr<Slot>> slots_;
  bool stopping_ = false;
  std::uint64_t next_id_ = 1;
  compute::DeviceInfo device_;
  std::vector<std::string> environments_;
  std::string start_error_;  // why the last start failed, "" once a worker is up
  Stats stats_;
};

}  // namespace swatchd::server
