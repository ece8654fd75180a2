#include "server/render_stack.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "compute/pipeline_cache.hpp"
#include "server/container_limits.hpp"
#include "server/worker_process.hpp"

namespace swatchd::server {

WorkerSizing size_workers(int cpus, int workers_flag) {
  cpus = std::max(1, cpus);
  WorkerSizing s;
  s.workers = workers_flag > 0 ? workers_flag : std::clamp(cpus, 2, 4);
  s.threads_per_worker = std::max(1, cpus / s.workers);
  return s;
}

std::uint64_t worker_memory_mb(const RenderStackConfig& c, int workers) {
  MemoryLimit limit;
  if (c.container_memory_bytes > 0) limit.bytes = c.container_memory_bytes;
  const auto share = worker_memory_share_mb(limit, workers);
  if (!share) return c.worker_memory_mb;
  return c.worker_memory_mb == 0 ? *share : std::min(c.worker_memory_mb, *share);
}

namespace {

WorkerSizing sizing_for(const RenderStackConfig& c) {
  WorkerSizing s = size_workers(c.cpus > 0 ? c.cpus : default_worker_count(), c.workers);
  s.memory_mb = worker_memory_mb(c, s.workers);
  return s;
}

WorkerPoolConfig pool_config(const RenderStackConfig& c, const WorkerSizing& sizing) {
  WorkerPoolConfig p;
  p.workers = sizing.workers;
  p.render_deadline = c.render_deadline;
  p.memory_limit_bytes = sizing.memory_mb << 20;
  p.environment = c.worker_environment;
  if (std::getenv("LP_NUM_THREADS") == nullptr)
    p.environment.emplace_back("LP_NUM_THREADS", std::to_string(sizing.threads_per_worker));
  // The effective cap (the flag's, or the container's share): a worker bounds what it keeps of
  // freed buffers by it (server/cli_config.cpp, renderer_from_environment).
  p.environment.emplace_back("SWATCHD_WORKER_MEMORY_MB", std::to_string(sizing.memory_mb));
  // lavapipe keeps no pipelines in a VkPipelineCache (its data is the header alone); what it
  // keeps is Mesa's shader cache of compiled kernels. Put that in the workers' cache folder too,
  // unless the operator placed it.
  const std::string dir = compute::pipeline_cache_dir(std::getenv);
  if (!dir.empty() && std::getenv("MESA_SHADER_CACHE_DIR") == nullptr) {
    std::error_code ec;  // Mesa creates the last level only; without the folder it caches nothing
    std::filesystem::create_directories(dir + "/mesa", ec);
    p.environment.emplace_back("MESA_SHADER_CACHE_DIR", dir + "/mesa");
  }
  return p;
}

SchedulerConfig scheduler_config(const RenderStackConfig& c) {
  SchedulerConfig s;
  s.budget_ms = double(c.render_budget_ms);
  s.max_deadline = c.render_deadline;
  s.max_queued = c.max_queued;
  s.batch_window = c.batch_window;
  s.max_batch_jobs = std::max(1, c.max_batch);
  return s;
}

}  // namespace

RenderStack::RenderStack(const RenderStackConfig& config)
    : sizing_(sizing_for(config)),
      pool_(std::make_unique<WorkerPoolRenderer>(pool_config(config, sizing_))),
      scheduler_(std::make_unique<Scheduler>(*pool_, *pool_, scheduler_config(config))) {}

RenderStack::~RenderStack() {
  scheduler_.reset();  // before the pool it renders on
  pool_.reset();
}

void RenderStack::cut(const std::string& reason) {
  scheduler_->cancel_queued(reason);
  pool_->cut_busy(reason);
}

RenderLoad StackRunner::load() const {
  const Scheduler::Stats s = stack_.scheduler().stats();
  std::uint64_t resident = 0;
  for (int pid : stack_.pool().worker_pids()) resident += resident_bytes(pid);
  return {s.running, s.queued, resident};
}

int StackRunner::retry_after_s() const {
  return std::max(1, int(std::ceil(stack_.scheduler().drain_estimate_ms() / 1000)));
}

}  // namespace swatchd::server
