// The JobStore shared by replicas (issue 12), in Redis (selected by SWATCHD_REDIS_URL): any
// replica takes a job, any replica answers its poll, its result and its cancel.
//   swatchd:jobs:queue        a list of queued ids; every replica's job threads pop it
//   swatchd:jobs:index        a sorted set of the ids held, scored by when they expire: the bound
//                             on the jobs held (expired ones are pruned at each submit)
//   swatchd:jobs:running      a sorted set of the running ids, scored by when their lease ends
//   swatchd:jobs:sizes        a hash: the bytes each held job stores (request, then result)
//   swatchd:jobs:bytes        their sum: the bound on the bytes held
//   swatchd:job:<id>          the state, a hash: status, times (ms since the epoch), progress,
//                             the problem (server/job_codec), the cancel flag, the running
//                             replica's lease and claim token, the leases lost
//   swatchd:job:<id>:request  the upload and query (server/job_codec), deleted once it has run
//   swatchd:job:<id>:result   the answer, SET with the time to live
// Every transition (submit, claim, progress, finish, cancel, lease expiry) is one Lua script, so
// replicas never both run a job or lose a cancel; a queued id is popped and claimed in one script,
// so a replica that dies cannot take a job with it. A running job holds a lease its replica
// renews; every replica looks for leases that ran out (and so does a poll): such a job (its
// replica died) is queued again, and fails with worker_crashed when it loses a second lease:
// never lost, never stuck "running". Bytes held are bounded by --max-job-bytes (the encoded
// requests and results), jobs by --max-jobs.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <mutex>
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
  // max_jobs, max_bytes, ttl, threads and lease as MemoryJobStoreConfig says. `can_render`
  // (empty: always) says whether this replica can render now: until it can (no render worker
  // is up yet), it takes no job, so that a replica starting up leaves the queue to the others.
  RedisJobStore(RedisAddress address, Runner runner, MemoryJobStoreConfig config,
                std::function<bool()> can_render = {});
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
  void keep_leases();  // renews this replica's leases, expires the ones that ran out anywhere
  void run_one(RedisClient& redis, const std::string& id, const std::string& token);
  void expire_lease(RedisClient& redis, std::string_view id, long long now);
  RedisReply call(const std::vector<std::string>& args);  // on front_, under front_mu_

  RedisAddress address_;
  Runner runner_;
  MemoryJobStoreConfig config_;
  std::function<bool()> can_render_;
  std::mutex front_mu_;
  RedisClient front_;
  std::mutex running_mu_;
  std::map<std::string, std::string> running_;  // id -> its claim token
  std::atomic<bool> stopping_{false}, draining_{false};
  std::vector<std::thread> threads_;
};

}  // namespace swatchd::server
