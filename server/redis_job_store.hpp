// The JobStore shared by replicas (issue 12), in Redis (selected by SWATCHD_REDIS_URL): any
// replica takes a job, any replica answers its poll, its result and its cancel.
//   swatchd:jobs:queue        a list of queued ids; every replica's job threads BRPOP it
//   swatchd:jobs:index        a sorted set of the ids held, scored by when they expire: the bound
//                             on the jobs held (expired ones are pruned at each submit)
//   swatchd:job:<id>          the state, a hash: status, times (ms since the epoch), progress,
//                             the problem (server/job_codec), the cancel flag, the running
//                             replica's lease
//   swatchd:job:<id>:request  the upload and query (server/job_codec), deleted once it has run
//   swatchd:job:<id>:result   the answer, SET with the time to live
// Every transition (submit, claim, finish, cancel, lease expiry) is one Lua script, so replicas
// never both run a job or lose a cancel. A running job holds a lease its replica renews; a poll
// that finds the lease run out (the replica died) fails the job with worker_crashed: never lost,
// never stuck "running". Bytes are bounded per job by the body limit and in all by --max-jobs
// (and Redis's own maxmemory), not by --max-job-bytes.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "server/job_store.hpp"
#include "server/memory_job_store.hpp"
#include "server/redis_client.hpp"

namespace swatchd::server {

class RedisJobStore final : public JobStore {
 public:
  using Runner = MemoryJobStore::Runner;
  // max_jobs, ttl and threads as for the in-memory store; max_bytes is not used.
  RedisJobStore(RedisAddress address, Runner runner, MemoryJobStoreConfig config,
                std::chrono::milliseconds lease = std::chrono::seconds(10));
  ~RedisJobStore() override;  // stops taking jobs; waits for the ones running here

  api::Expected<std::string> submit(SwatchRequest request) override;
  std::optional<JobState> state(std::string_view id) override;
  std::optional<JobOutput> result(std::string_view id) override;
  bool cancel(std::string_view id) override;
  int active() override;
  void drain() override;

  // PING: nullopt when Redis answers (serve checks this before it listens).
  static std::optional<std::string> check(const RedisAddress& address);

 private:
  void work();
  void renew_leases();
  void run_one(RedisClient& redis, const std::string& id);
  RedisReply call(const std::vector<std::string>& args);  // on front_, under front_mu_

  RedisAddress address_;
  Runner runner_;
  MemoryJobStoreConfig config_;
  std::chrono::milliseconds lease_;
  std::mutex front_mu_;
  RedisClient front_;
  std::mutex running_mu_;
  std::set<std::string> running_;
  std::atomic<bool> stopping_{false}, draining_{false};
  std::vector<std::thread> threads_;
};

}  // namespace swatchd::server
