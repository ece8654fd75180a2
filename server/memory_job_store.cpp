#include "server/memory_job_store.hpp"

#include <algorithm>

#include "server/job_id.hpp"

namespace swatchd::server {
namespace {

using SystemClock = std::chrono::system_clock;

bool finished(JobStatus s) {
  return s == JobStatus::Done || s == JobStatus::Failed || s == JobStatus::Cancelled;
}

}  // namespace

const char* to_string(JobStatus status) {
  switch (status) {
    case JobStatus::Queued:
      return "queued";
    case JobStatus::Running:
      return "running";
    case JobStatus::Done:
      return "done";
    case JobStatus::Failed:
      return "failed";
    case JobStatus::Cancelled:
      return "cancelled";
  }
  return "failed";
}

MemoryJobStore::MemoryJobStore(Runner runner, MemoryJobStoreConfig config)
    : runner_(std::move(runner)), config_(config) {
  for (int i = 0; i < std::max(1, config_.threads); ++i)
    threads_.emplace_back([this] { run_jobs(); });
}

MemoryJobStore::~MemoryJobStore() {
  {
    std::lock_guard lock(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
  for (auto& t : threads_) t.join();
}

std::uint64_t MemoryJobStore::request_bytes(const SwatchRequest& r) {
  std::uint64_t n = r.upload.document.size();
  for (const auto& [name, bytes] : r.upload.resources) n += name.size() + bytes.size();
  if (r.environment_bytes) n += r.environment_bytes->size();
  for (const auto& [k, v] : r.params) n += k.size() + v.size();
  return n;
}

void MemoryJobStore::expire(SystemClock::time_point now) {
  for (auto it = jobs_.begin(); it != jobs_.end();) {
    const JobState& s = it->second->state;
    if (finished(s.status) && now - s.finished > config_.ttl) {
      bytes_ -= it->second->bytes;
      it = jobs_.erase(it);
    } else {
      ++it;
    }
  }
}

api::Expected<std::string> MemoryJobStore::submit(SwatchRequest request) {
  auto job = std::make_shared<Job>();
  job->bytes = request_bytes(request);
  job->request = std::move(request);
  job->state.id = new_job_id();
  if (job->state.id.empty())
    return api::make_error(api::ErrorCode::Internal, "no random bytes for a job id");
  job->state.created = SystemClock::now();
  {
    std::lock_guard lock(mu_);
    expire(job->state.created);
    if (int(jobs_.size()) >= config_.max_jobs || bytes_ + job->bytes > config_.max_bytes) {
      auto e = api::make_error(api::ErrorCode::Busy,
                               "the job store holds " + std::to_string(jobs_.size()) + " jobs (" +
                                   std::to_string(bytes_) + " bytes); its bound is " +
                                   std::to_string(config_.max_jobs) + " jobs, " +
                                   std::to_string(config_.max_bytes) + " bytes");
      e.retry_after_s = 5;
      return e;
    }
    bytes_ += job->bytes;
    jobs_.emplace(job->state.id, job);
    queue_.push_back(job);
  }
  cv_.notify_one();
  return job->state.id;
}

void MemoryJobStore::run_jobs() {
  for (;;) {
    std::shared_ptr<Job> job;
    {
      std::unique_lock lock(mu_);
      cv_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
      job = queue_.front();
      queue_.pop_front();
      if (job->state.status != JobStatus::Queued) continue;  // cancelled while queued
      job->state.status = JobStatus::Running;
      job->state.started = SystemClock::now();
      ++running_;
    }
    auto response = runner_(job->request, [this, job](int done, int total) {
      std::lock_guard lock(mu_);
      job->state.swatches_done = done;
      job->state.swatches_total = total;
    });
    std::lock_guard lock(mu_);
    --running_;
    const std::uint64_t request_size = job->bytes;
    job->request = SwatchRequest{};
    job->state.finished = SystemClock::now();
    if (job->cancel_requested) {
      job->state.status = JobStatus::Cancelled;
    } else if (!response) {
      job->state.status = JobStatus::Failed;
      job->state.problem = response.error();
    } else {
      job->state.status = JobStatus::Done;
      job->state.swatches_done = job->state.swatches_total = response->stats.swatches;
      job->output = {std::move(response->body), std::move(response->content_type),
                     std::move(response->headers)};
    }
    // The request's bytes are released, the result's held (within the bound: past it the job
    // fails rather than growing the store).
    const std::uint64_t result_size = job->output.body.size();
    bytes_ -= request_size;
    if (bytes_ + result_size > config_.max_bytes) {
      job->output = {};
      job->state.status = JobStatus::Failed;
      job->state.problem = api::make_error(
          api::ErrorCode::LimitExceeded,
          "the result (" + std::to_string(result_size) + " bytes) does not fit in the job store");
      job->bytes = 0;
    } else {
      job->bytes = result_size;
      bytes_ += result_size;
    }
  }
}

std::optional<JobState> MemoryJobStore::state(std::string_view id) {
  std::lock_guard lock(mu_);
  expire(SystemClock::now());
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return std::nullopt;
  return it->second->state;
}

std::optional<JobOutput> MemoryJobStore::result(std::string_view id) {
  std::lock_guard lock(mu_);
  expire(SystemClock::now());
  const auto it = jobs_.find(id);
  if (it == jobs_.end() || it->second->state.status != JobStatus::Done) return std::nullopt;
  return it->second->output;
}

bool MemoryJobStore::cancel(std::string_view id) {
  std::lock_guard lock(mu_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return false;
  Job& job = *it->second;
  if (job.state.status == JobStatus::Queued) {
    job.state.status = JobStatus::Cancelled;
    job.state.finished = SystemClock::now();
    bytes_ -= job.bytes;
    job.bytes = 0;
    job.request = SwatchRequest{};
  } else if (job.state.status == JobStatus::Running) {
    job.cancel_requested = true;
  }
  return true;
}

int MemoryJobStore::active() {
  std::lock_guard lock(mu_);
  int queued = 0;
  for (const auto& job : queue_) queued += job->state.status == JobStatus::Queued;
  return queued + running_;
}

}  // namespace swatchd::server
