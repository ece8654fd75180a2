// What `swatchd serve` renders with: the worker pool (server/worker_pool) behind the scheduler
// (server/scheduler), sized from the CPUs to plan for (server/container_limits), and the
// RenderRunner the routes call. The HTTP process itself never creates a Vulkan device. Design:
// docs/scheduler.md.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>

#include "server/render_runner.hpp"
#include "server/scheduler.hpp"
#include "server/swatch_service.hpp"
#include "server/worker_pool.hpp"

namespace swatchd::server {

// The knobs of `serve` that size and bound rendering (flags and variables: cli_config.cpp).
struct RenderStackConfig {
  int workers = 0;  // worker processes; 0 = from the CPUs (size_workers)
  int cpus = 0;     // CPUs to plan for (the quota, else the online CPUs); 0 = online
  std::uint64_t worker_memory_mb = 4096;     // resident memory of one worker; 0 = none
  std::uint64_t container_memory_bytes = 0;  // the container's memory limit (0 = none): caps it
  std::chrono::milliseconds render_deadline{120000};  // the server maximum: queue + render
  std::uint64_t render_budget_ms = 600000;            // estimated render time over it: 422
  std::chrono::microseconds batch_window{2000};       // dynamic batching: longest extra wait
  int max_batch = 64;                                 // dynamic batching: swatches per dispatch
  int max_queued = 8;                                 // waiting renders; more: 503 busy
  std::vector<std::pair<std::string, std::string>> worker_environment;  // e.g. SWATCHD_FAULT
};

struct WorkerSizing {
  int workers = 2;              // two at least: previews keep a lane while a long render runs
  int threads_per_worker = 1;   // LP_NUM_THREADS of each, so workers x threads ~ the CPUs
  std::uint64_t memory_mb = 0;  // each worker's resident limit; 0 = none
};
// workers_flag > 0 is taken as given; else clamp(cpus, 2, 4). threads = max(1, cpus / workers).
WorkerSizing size_workers(int cpus, int workers_flag);
// The smaller of `worker_memory_mb` (0 = none) and the workers' share of a container memory
// limit (server/container_limits), so that the workers together stay under the limit.
std::uint64_t worker_memory_mb(const RenderStackConfig& config, int workers);

class RenderStack {
 public:
  // Starts the workers (they come up in the background; ready() says when one has).
  // LP_NUM_THREADS is set per worker from size_workers unless this process's environment has
  // one already (then the workers inherit it).
  explicit RenderStack(const RenderStackConfig& config);
  ~RenderStack();  // answers what is queued, waits for renders in flight, ends the workers

  compute::Renderer& renderer() { return *scheduler_; }
  Scheduler& scheduler() { return *scheduler_; }
  WorkerPoolRenderer& pool() { return *pool_; }
  const WorkerSizing& sizing() const { return sizing_; }
  bool ready() const { return pool_->ready(); }
  // The end of a shutdown's grace: queued and running renders are answered 503 not_ready now.
  void cut(const std::string& reason);

 private:
  WorkerSizing sizing_;
  std::unique_ptr<WorkerPoolRenderer> pool_;
  std::unique_ptr<Scheduler> scheduler_;
};

// The routes' runner in `serve`: SwatchService::handle on the request's thread, whose render goes
// through the scheduler (service must have been built on stack.renderer()).
class StackRunner final : public RenderRunner {
 public:
  StackRunner(SwatchService& service, RenderStack& stack) : service_(service), stack_(stack) {}
  api::Expected<SwatchResponse> run(const SwatchRequest& request) override {
    return service_.handle(request);
  }
  api::Expected<SwatchResponse> run_with_progress(const SwatchRequest& request,
                                                  const RenderProgress& progress) override {
    return service_.handle(request, progress);
  }
  RenderLoad load() const override;
  bool ready() const override { return stack_.ready(); }
  int retry_after_s() const override;

 private:
  SwatchService& service_;
  RenderStack& stack_;
};

}  // namespace swatchd::server
