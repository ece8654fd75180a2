// The in-memory JobStore: jobs of one process, run by its own threads through a runner (in
// `serve`, SwatchService::handle over the scheduler), bounded in count and bytes (request and
// result), finished jobs forgotten after a TTL. Thread-safe.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "server/job_store.hpp"

namespace swatchd::server {

struct MemoryJobStoreConfig {
  int max_jobs = 64;                       // queued, running and finished ones held
  std::uint64_t max_bytes = 512ull << 20;  // their requests and results
  std::chrono::seconds ttl{600};           // a finished job is kept this long
  int threads = 1;                         // jobs run at once (the scheduler batches below)
  // The Redis store: a running job's lease. Its replica renews it every quarter; one that stops
  // renewing (it died) has its job requeued, once, by any replica.
  std::chrono::milliseconds lease{10000};
};

class MemoryJobStore final : public JobStore {
 public:
  // Renders a job, telling the progress as it goes (on the job's thread).
  using Runner =
      std::function<api::Expected<SwatchResponse>(const SwatchRequest&, const RenderProgress&)>;
  MemoryJobStore(Runner runner, MemoryJobStoreConfig config);
  ~MemoryJobStore() override;  // queued jobs are dropped; running ones are waited for

  api::Expected<std::string> submit(SwatchRequest request) override;
  std::optional<JobState> state(std::string_view id) override;
  std::optional<JobOutput> result(std::string_view id) override;
  bool cancel(std::string_view id) override;
  int active() override;

 private:
  struct Job {
    JobState state;
    SwatchRequest request;  // cleared once it has run
    JobOutput output;
    std::uint64_t bytes = 0;
    bool cancel_requested = false;
  };
  void run_jobs();
  void expire(std::chrono::system_clock::time_point now);  // under mu_
  static std::uint64_t request_bytes(const SwatchRequest& r);

  Runner runner_;
  MemoryJobStoreConfig config_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::map<std::string, std::shared_ptr<Job>, std::less<>> jobs_;
  std::deque<std::shared_ptr<Job>> queue_;
  int running_ = 0;
  std::uint64_t bytes_ = 0;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace swatchd::server
