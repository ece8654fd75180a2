#include "server/scheduler.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

#include "server/cost_model.hpp"

namespace swatchd::server {
namespace {

std::string seconds(double ms) {
  char buf[32];
  std::snprintf(buf, sizeof buf, ms < 10000 ? "%.2f s" : "%.0f s", ms / 1000);
  return buf;
}

bool same_quality(const api::Quality& a, const api::Quality& b) {
  return a.preset == b.preset && a.integrator == b.integrator && a.lighting == b.lighting &&
         a.samples == b.samples && a.aa == b.aa && a.env_width == b.env_width &&
         a.prefilter_samples == b.prefilter_samples && a.specular_levels == b.specular_levels &&
         a.irradiance_width == b.irradiance_width && a.precision == b.precision &&
         a.bounces == b.bounces && a.transmission_samples == b.transmission_samples &&
         a.target_error == b.target_error && a.seed == b.seed;
}

// The jobs of `part` out of a coalesced result: images, variants and truncation in job order.
compute::RenderResult slice_result(const compute::RenderResult& all, std::size_t first,
                                   std::size_t count) {
  compute::RenderResult r;
  auto range = [&](const auto& v) {
    using V = std::decay_t<decltype(v)>;
    if (v.size() < first + count) return V{};
    return V(v.begin() + std::ptrdiff_t(first), v.begin() + std::ptrdiff_t(first + count));
  };
  r.linear = range(all.linear);
  r.display = range(all.display);
  r.job_variants = range(all.job_variants);
  r.truncation_max = range(all.truncation_max);
  r.truncation = range(all.truncation);
  r.job_samples = range(all.job_samples);
  r.job_std_error = range(all.job_std_error);
  r.variants = r.job_variants;
  std::sort(r.variants.begin(), r.variants.end());
  r.variants.erase(std::unique(r.variants.begin(), r.variants.end()), r.variants.end());
  r.render_ms = all.render_ms;
  r.tonemap_ms = all.tonemap_ms;
  r.prepare_ms = all.prepare_ms;
  r.dispatches = all.dispatches;
  r.samples = all.samples;
  // What the dispatch did once (compiles, the environment lookup) is counted in its first slice.
  if (first == 0) {
    r.variants_compiled = all.variants_compiled;
    r.compile_ms = all.compile_ms;
    r.environment_hits = all.environment_hits;
    r.environment_misses = all.environment_misses;
  }
  r.std_error_rms = all.std_error_rms;
  r.std_error_max = all.std_error_max;
  return r;
}

// One batch of several requests' jobs; texture indices are moved past the earlier textures.
compute::RenderBatch merge(const std::vector<const compute::RenderBatch*>& parts) {
  compute::RenderBatch out;
  out.settings = parts.front()->settings;
  for (const compute::RenderBatch* p : parts) {
    const int offset = int(out.textures.size());
    for (compute::SwatchJob job : p->jobs) {
      for (auto& t : job.material.textures)
        if (t.texture >= 0) t.texture += offset;
      out.jobs.push_back(std::move(job));
    }
    out.textures.insert(out.textures.end(), p->textures.begin(), p->textures.end());
  }
  return out;
}

}  // namespace

bool batch_coalescible(const compute::RenderBatch& b) {
  if (b.settings.quality.integrator != api::Integrator::SplitSum) return false;
  return std::none_of(b.jobs.begin(), b.jobs.end(),
                      [](const compute::SwatchJob& j) { return j.material.transmission > 0; });
}

bool batches_compatible(const compute::RenderBatch& a, const compute::RenderBatch& b) {
  if (!batch_coalescible(a) || !batch_coalescible(b)) return false;
  const auto& x = a.settings;
  const auto& y = b.settings;
  return x.size == y.size && x.model == y.model && x.background.kind == y.background.kind &&
         x.background.srgb == y.background.srgb && x.tonemap == y.tonemap &&
         x.want_display == y.want_display && x.want_linear == y.want_linear &&
         compute::environment_key(x) == compute::environment_key(y) &&
         same_quality(x.quality, y.quality) && x.want_truncation == y.want_truncation &&
         x.all_features == y.all_features;
}

struct Scheduler::Job {
  const compute::RenderBatch* batch = nullptr;
  double estimate_ms = 0;
  bool is_short = false;
  Clock::time_point enqueued, deadline;
  std::optional<api::Expected<compute::RenderResult>> result;  // set once, under the mutex
  bool taken = false;                                          // a runner has it
  Clock::time_point started;                                   // when a runner took it
  bool released = false;  // the runner no longer reads *batch (a merged copy is rendering)
};

Scheduler::Scheduler(RenderBackend& backend, compute::Renderer& info, SchedulerConfig config)
    : backend_(backend),
      info_(info),
      config_(std::move(config)),
      workers_(std::max(1, backend.workers())) {
  for (int i = 0; i < workers_; ++i) runners_.emplace_back([this] { run_worker_lane(); });
}

Scheduler::~Scheduler() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  cv_.notify_all();
  for (auto& t : runners_) t.join();
}

api::Expected<compute::RenderResult> Scheduler::render(const compute::RenderBatch& batch) {
  return render(batch, Clock::now() + config_.max_deadline);
}

api::Expected<compute::RenderResult> Scheduler::render(const compute::RenderBatch& batch,
                                                       Clock::time_point deadline) {
  const auto now = Clock::now();
  deadline = std::min(deadline, now + config_.max_deadline);
  auto job = std::make_shared<Job>();
  job->batch = &batch;
  job->estimate_ms = estimate_cost(batch).ms;
  job->is_short = job->estimate_ms <= config_.short_ms;
  job->enqueued = now;
  job->deadline = deadline;

  std::unique_lock lock(mutex_);
  if (job->estimate_ms > config_.budget_ms) {
    ++stats_.refused_cost;
    return api::make_error(
        api::ErrorCode::LimitExceeded,
        "render budget: this request is estimated at " + seconds(job->estimate_ms) +
            " of rendering, over the budget of " + seconds(config_.budget_ms) +
            " per request (--render-budget-ms / SWATCHD_RENDER_BUDGET_MS); lower size, the "
            "number of swatches (materials x ior), samples or quality",
        "quality");
  }
  if (stopping_) return api::make_error(api::ErrorCode::NotReady, "the scheduler is stopping");
  // max_queued counts requests that wait for a worker: those an idle runner takes at once do not.
  const int idle_runners = std::max(0, workers_ - running_short_ - running_long_);
  if (int(short_queue_.size() + long_queue_.size()) >= config_.max_queued + idle_runners) {
    ++stats_.refused_full;
    auto e = api::make_error(api::ErrorCode::Busy,
                             "the render queue is full (" + std::to_string(config_.max_queued) +
                                 " waiting, --max-queued / SWATCHD_MAX_QUEUED); its estimated "
                                 "drain time is " +
                                 seconds(drain_ms()) + "; retry after Retry-After seconds");
    e.retry_after_s = std::max(1, int(std::ceil(drain_ms() / 1000)));
    return e;
  }
  ++stats_.admitted;
  (job->is_short ? short_queue_ : long_queue_).push_back(job);
  cv_.notify_all();
  cv_.wait_until(lock, deadline, [&] { return job->result.has_value(); });
  if (job->result) return std::move(*job->result);
  if (!job->taken) {
    auto& q = job->is_short ? short_queue_ : long_queue_;
    q.erase(std::remove(q.begin(), q.end(), job), q.end());
    ++stats_.expired_queued;
    return api::make_error(api::ErrorCode::DeadlineExceeded,
                           "the request waited in the render queue past its deadline (the "
                           "server maximum is --render-deadline-ms / SWATCHD_RENDER_DEADLINE_MS "
                           "= " +
                               std::to_string(config_.max_deadline.count()) + " ms)");
  }
  // It runs, alone (the backend ends it at this deadline) or merged with requests whose
  // deadlines are later: answer as soon as the runner no longer reads our batch.
  cv_.wait(lock, [&] { return job->result.has_value() || job->released; });
  if (job->result && !job->result->ok()) return std::move(*job->result);
  return api::make_error(api::ErrorCode::DeadlineExceeded,
                         "the render did not finish before the request's deadline");
}

// Each runner is one worker's lane: it takes the next work its lane may run and runs it.
void Scheduler::run_worker_lane() {
  std::unique_lock lock(mutex_);
  while (true) {
    auto group = take_work(lock);
    if (group.empty()) {
      if (stopping_ && short_queue_.empty() && long_queue_.empty()) return;
      continue;
    }
    lock.unlock();
    dispatch(group);
    lock.lock();
  }
}

// Under the lock; waits until there is work this runner may take. Short requests first (with
// any compatible ones queued behind them, within the batching window); long ones only while
// reserved_short_workers stay free for short ones.
std::vector<std::shared_ptr<Scheduler::Job>> Scheduler::take_work(
    std::unique_lock<std::mutex>& lock) {
  const int long_cap =
      workers_ >= 2 ? std::max(1, workers_ - config_.reserved_short_workers) : workers_;
  for (;;) {
    if (stopping_ && short_queue_.empty() && long_queue_.empty()) return {};
    // A long render starts when its lane has room and the short lane keeps its reserve (or has
    // nothing waiting); with one worker, once it has waited ten short renders' worth.
    const bool long_turn = !long_queue_.empty() && running_long_ < long_cap &&
                           (short_queue_.empty() ||
                            (workers_ >= 2 && running_short_ >= config_.reserved_short_workers) ||
                            Clock::now() - long_queue_.front()->enqueued >
                                std::chrono::duration<double, std::milli>(10 * config_.short_ms));
    if (long_turn) {
      auto job = long_queue_.front();
      long_queue_.pop_front();
      job->taken = true;
      job->started = Clock::now();
      running_ms_ += job->estimate_ms;
      ++running_long_;
      return {job};
    }
    if (!short_queue_.empty()) {
      const auto head = short_queue_.front();
      std::vector<std::shared_ptr<Job>> group{head};
      std::size_t jobs = head->batch->jobs.size();
      for (auto it = short_queue_.begin() + 1; it != short_queue_.end(); ++it) {
        if (jobs + (*it)->batch->jobs.size() > std::size_t(config_.max_batch_jobs)) continue;
        if (!batches_compatible(*head->batch, *(*it)->batch)) continue;
        group.push_back(*it);
        jobs += (*it)->batch->jobs.size();
      }
      // Wait for more only when others are rendering (so company is likely) and the window
      // has not passed; an idle service answers at once.
      const auto window_end = head->enqueued + config_.batch_window;
      const bool busy = running_short_ + running_long_ > 0;
      if (busy && batch_coalescible(*head->batch) && jobs < std::size_t(config_.max_batch_jobs) &&
          Clock::now() < window_end && !stopping_) {
        cv_.wait_until(lock, window_end);
        continue;
      }
      for (const auto& j : group) {
        short_queue_.erase(std::find(short_queue_.begin(), short_queue_.end(), j));
        j->taken = true;
        j->started = Clock::now();
        running_ms_ += j->estimate_ms;
      }
      ++running_short_;
      return group;
    }
    cv_.wait(lock);
  }
}

void Scheduler::dispatch(const std::vector<std::shared_ptr<Job>>& group) {
  Clock::time_point deadline = group.front()->deadline;
  for (const auto& j : group) deadline = std::max(deadline, j->deadline);
  std::optional<api::Expected<compute::RenderResult>> result;
  const auto render_start = Clock::now();
  if (group.size() == 1) {
    result = backend_.render(*group.front()->batch, deadline);
  } else {
    std::vector<const compute::RenderBatch*> parts;
    for (const auto& j : group) parts.push_back(j->batch);
    const compute::RenderBatch merged = merge(parts);
    {
      std::lock_guard lock(mutex_);
      for (const auto& j : group) j->released = true;
    }
    cv_.notify_all();
    result = backend_.render(merged, deadline);
  }
  if (config_.observer) {
    const auto ms = [](auto d) { return std::chrono::duration<double, std::milli>(d).count(); };
    for (const auto& j : group)
      config_.observer({ms(j->started - j->enqueued), ms(Clock::now() - render_start),
                        int(group.size()), result->ok()});
  }
  std::lock_guard lock(mutex_);
  ++stats_.dispatches;
  stats_.coalesced += int(group.size()) - 1;
  std::size_t first = 0;
  for (const auto& j : group) {
    const std::size_t n = j->batch->jobs.size();
    if (!result->ok())
      j->result = result->error();
    else if (group.size() == 1)
      j->result = std::move(**result);
    else
      j->result = slice_result(**result, first, n);
    if (j->result->ok())
      (*j->result)->queue_ms =
          std::chrono::duration<double, std::milli>(j->started - j->enqueued).count();
    first += n;
    running_ms_ -= j->estimate_ms;
  }
  (group.front()->is_short ? running_short_ : running_long_) -= 1;
  cv_.notify_all();
}

// The queue's estimated time to empty, over every worker.
double Scheduler::drain_ms() const {
  double ms = running_ms_;
  for (const auto& j : short_queue_) ms += j->estimate_ms;
  for (const auto& j : long_queue_) ms += j->estimate_ms;
  return ms / workers_;
}

void Scheduler::cancel_queued(const std::string& reason) {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    for (auto* q : {&short_queue_, &long_queue_}) {
      for (const auto& j : *q) j->result = api::make_error(api::ErrorCode::NotReady, reason);
      q->clear();
    }
  }
  cv_.notify_all();
}

double Scheduler::drain_estimate_ms() const {
  std::lock_guard lock(mutex_);
  return drain_ms();
}

Scheduler::Stats Scheduler::stats() const {
  std::lock_guard lock(mutex_);
  Stats s = stats_;
  s.queued = int(short_queue_.size() + long_queue_.size());
  s.running = running_short_ + running_long_;
  return s;
}

}  // namespace swatchd::server
