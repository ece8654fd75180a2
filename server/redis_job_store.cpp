#include "server/redis_job_store.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <map>

#include "server/job_codec.hpp"
#include "server/job_id.hpp"

namespace swatchd::server {
namespace {

using SystemClock = std::chrono::system_clock;
using std::chrono::milliseconds;

const std::string kQueue = "swatchd:jobs:queue";
const std::string kIndex = "swatchd:jobs:index";
constexpr long long kLiveScore = 1LL << 60;  // a job not finished yet never expires from the index

std::string job_key(std::string_view id) {
  return "swatchd:job:" + std::string(id);
}

long long now_ms() {
  return std::chrono::duration_cast<milliseconds>(SystemClock::now().time_since_epoch()).count();
}

SystemClock::time_point from_ms(long long ms) {
  return SystemClock::time_point(
      std::chrono::duration_cast<SystemClock::duration>(milliseconds(ms)));
}

long long number(const std::string& s) {
  long long v = 0;
  std::from_chars(s.data(), s.data() + s.size(), v);
  return v;
}

// Ids are 32 hex digits: anything else is unknown without asking Redis (and never a key pattern).
bool plausible_id(std::string_view id) {
  return id.size() == 32 && std::all_of(id.begin(), id.end(), [](char c) {
           return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
         });
}

api::ApiError unavailable(const std::string& why) {
  auto e = api::make_error(api::ErrorCode::NotReady, "the job store is unavailable: " + why);
  e.retry_after_s = 2;
  return e;
}

// KEYS: index, queue, job, request. ARGV: now, max_jobs, id, request bytes.
constexpr const char* kSubmit = R"(
redis.call('zremrangebyscore', KEYS[1], '-inf', ARGV[1])
local n = redis.call('zcard', KEYS[1])
if n >= tonumber(ARGV[2]) then return n end
redis.call('hset', KEYS[3], 'status', 'queued', 'created', ARGV[1], 'done', 0, 'total', 0)
redis.call('set', KEYS[4], ARGV[4])
redis.call('zadd', KEYS[1], ARGV[5], ARGV[3])
redis.call('lpush', KEYS[2], ARGV[3])
return -1)";

// KEYS: job. ARGV: now, lease until. 1 when this replica now runs the job.
constexpr const char* kClaim = R"(
if redis.call('hget', KEYS[1], 'status') ~= 'queued' then return 0 end
redis.call('hset', KEYS[1], 'status', 'running', 'started', ARGV[1], 'lease', ARGV[2])
return 1)";

// KEYS: job, request, result, index. ARGV: status, now, ttl s, id, result, problem, done, total,
// expiry score.
constexpr const char* kFinish = R"(
redis.call('del', KEYS[2])
if redis.call('exists', KEYS[1]) == 0 then return 0 end
local status = ARGV[1]
if redis.call('hget', KEYS[1], 'cancel') == '1' then status = 'cancelled' end
if redis.call('hget', KEYS[1], 'status') ~= 'running' then return 0 end
redis.call('hset', KEYS[1], 'status', status, 'finished', ARGV[2])
if status == 'done' then
  redis.call('hset', KEYS[1], 'done', ARGV[7], 'total', ARGV[8])
  redis.call('set', KEYS[3], ARGV[5], 'EX', ARGV[3])
elseif status == 'failed' then
  redis.call('hset', KEYS[1], 'problem', ARGV[6])
end
redis.call('expire', KEYS[1], ARGV[3])
redis.call('zadd', KEYS[4], ARGV[9], ARGV[4])
return 1)";

// KEYS: job, queue, request, index. ARGV: id, now, ttl s, expiry score. 0: unknown id.
constexpr const char* kCancel = R"(
local s = redis.call('hget', KEYS[1], 'status')
if not s then return 0 end
if s == 'queued' then
  redis.call('hset', KEYS[1], 'status', 'cancelled', 'finished', ARGV[2])
  redis.call('lrem', KEYS[2], 0, ARGV[1])
  redis.call('del', KEYS[3])
  redis.call('expire', KEYS[1], ARGV[3])
  redis.call('zadd', KEYS[4], ARGV[4], ARGV[1])
elseif s == 'running' then
  redis.call('hset', KEYS[1], 'cancel', '1')
end
return 1)";

// KEYS: job, request, index. ARGV: now, problem, ttl s, id, expiry score. A running job whose
// lease ran out (its replica died) fails.
constexpr const char* kExpireLease = R"(
if redis.call('hget', KEYS[1], 'status') ~= 'running' then return 0 end
if tonumber(redis.call('hget', KEYS[1], 'lease') or '0') >= tonumber(ARGV[1]) then return 0 end
redis.call('hset', KEYS[1], 'status', 'failed', 'finished', ARGV[1], 'problem', ARGV[2])
redis.call('del', KEYS[2])
redis.call('expire', KEYS[1], ARGV[3])
redis.call('zadd', KEYS[3], ARGV[5], ARGV[4])
return 1)";

std::optional<JobStatus> parse_status(const std::string& s) {
  for (JobStatus st : {JobStatus::Queued, JobStatus::Running, JobStatus::Done, JobStatus::Failed,
                       JobStatus::Cancelled})
    if (s == to_string(st)) return st;
  return std::nullopt;
}

}  // namespace

RedisJobStore::RedisJobStore(RedisAddress address, Runner runner, MemoryJobStoreConfig config,
                             milliseconds lease)
    : address_(std::move(address)),
      runner_(std::move(runner)),
      config_(config),
      lease_(lease),
      front_(address_) {
  for (int i = 0; i < std::max(1, config_.threads); ++i) threads_.emplace_back([this] { work(); });
  threads_.emplace_back([this] { renew_leases(); });
}

RedisJobStore::~RedisJobStore() {
  stopping_ = true;
  for (auto& t : threads_) t.join();
}

std::optional<std::string> RedisJobStore::check(const RedisAddress& address) {
  RedisClient c(address);
  auto r = c.command({"PING"});
  if (!r.ok()) return r.str;
  return std::nullopt;
}

RedisReply RedisJobStore::call(const std::vector<std::string>& args) {
  std::lock_guard lock(front_mu_);
  return front_.command(args);
}

api::Expected<std::string> RedisJobStore::submit(SwatchRequest request) {
  const std::string id = new_job_id();
  if (id.empty()) return api::make_error(api::ErrorCode::Internal, "no random bytes for a job id");
  const long long now = now_ms();
  auto r = call({"EVAL", kSubmit, "4", kIndex, kQueue, job_key(id), job_key(id) + ":request",
                 std::to_string(now), std::to_string(config_.max_jobs), id,
                 encode_job_request(request), std::to_string(kLiveScore)});
  if (!r.ok()) return unavailable(r.str);
  if (r.integer >= 0) {
    auto e = api::make_error(api::ErrorCode::Busy,
                             "the job store holds " + std::to_string(r.integer) +
                                 " jobs; its bound is " + std::to_string(config_.max_jobs) +
                                 " jobs (SWATCHD_MAX_JOBS)");
    e.retry_after_s = 5;
    return e;
  }
  return id;
}

std::optional<JobState> RedisJobStore::state(std::string_view id) {
  if (!plausible_id(id)) return std::nullopt;
  const std::string key = job_key(id);
  for (int attempt = 0; attempt < 2; ++attempt) {
    auto r = call({"HGETALL", key});
    if (!r.ok() || r.type != RedisReply::Type::Array || r.elements.empty()) return std::nullopt;
    std::map<std::string, std::string> f;
    for (std::size_t i = 0; i + 1 < r.elements.size(); i += 2)
      f[r.elements[i].str] = r.elements[i + 1].str;
    const auto status = parse_status(f["status"]);
    if (!status) return std::nullopt;
    const long long now = now_ms();
    if (*status == JobStatus::Running && number(f["lease"]) < now && attempt == 0) {
      const auto problem = api::make_error(
          api::ErrorCode::WorkerCrashed,
          "the replica running this job stopped before it finished (its lease ran out); "
          "submit it again");
      call({"EVAL", kExpireLease, "3", key, key + ":request", kIndex, std::to_string(now),
            encode_job_problem(problem), std::to_string(config_.ttl.count()), std::string(id),
            std::to_string(now + config_.ttl.count() * 1000)});
      continue;  // read it again: failed now, or renewed meanwhile
    }
    JobState s;
    s.id = std::string(id);
    s.status = *status;
    s.swatches_done = static_cast<int>(number(f["done"]));
    s.swatches_total = static_cast<int>(number(f["total"]));
    s.created = from_ms(number(f["created"]));
    if (f.count("started")) s.started = from_ms(number(f["started"]));
    if (f.count("finished")) s.finished = from_ms(number(f["finished"]));
    if (f.count("problem")) {
      auto p = decode_job_problem(f["problem"]);
      s.problem = p ? *p
                    : api::make_error(api::ErrorCode::Internal,
                                      "the job failed; its stored problem does not decode");
    }
    return s;
  }
  return std::nullopt;
}

std::optional<JobOutput> RedisJobStore::result(std::string_view id) {
  if (!plausible_id(id)) return std::nullopt;
  auto r = call({"GET", job_key(id) + ":result"});
  if (!r.ok() || r.type != RedisReply::Type::String) return std::nullopt;
  auto out = decode_job_output(r.str);
  if (!out) return std::nullopt;
  return *out;
}

bool RedisJobStore::cancel(std::string_view id) {
  if (!plausible_id(id)) return false;
  const std::string key = job_key(id);
  const long long now = now_ms();
  auto r = call({"EVAL", kCancel, "4", key, kQueue, key + ":request", kIndex, std::string(id),
                 std::to_string(now), std::to_string(config_.ttl.count()),
                 std::to_string(now + config_.ttl.count() * 1000)});
  return r.ok() && r.integer == 1;
}

int RedisJobStore::active() {
  std::lock_guard lock(running_mu_);
  return static_cast<int>(running_.size());
}

void RedisJobStore::drain() {
  draining_ = true;
}

void RedisJobStore::work() {
  RedisClient redis(address_);
  while (!stopping_) {
    if (draining_) {
      std::this_thread::sleep_for(milliseconds(100));
      continue;
    }
    auto r = redis.command({"BRPOP", kQueue, "1"}, milliseconds(1000));
    if (!r.ok()) {
      std::fprintf(stderr, "swatchd: job store: %s\n", r.str.c_str());
      std::this_thread::sleep_for(milliseconds(1000));
      continue;
    }
    if (r.type != RedisReply::Type::Array || r.elements.size() != 2) continue;  // timed out
    run_one(redis, r.elements[1].str);
  }
}

void RedisJobStore::run_one(RedisClient& redis, const std::string& id) {
  const std::string key = job_key(id);
  {
    std::lock_guard lock(running_mu_);
    running_.insert(id);  // counted (and its lease renewed) from before the claim
  }
  const auto forget = [&] {
    std::lock_guard lock(running_mu_);
    running_.erase(id);
  };
  const long long now = now_ms();
  auto claimed = redis.command(
      {"EVAL", kClaim, "1", key, std::to_string(now), std::to_string(now + lease_.count())});
  if (!claimed.ok() || claimed.integer != 1) return forget();  // cancelled, or taken
  auto bytes = redis.command({"GET", key + ":request"});
  std::string status = "failed", output, problem;
  int swatches = 0;
  if (bytes.type != RedisReply::Type::String) {
    problem = encode_job_problem(
        api::make_error(api::ErrorCode::Internal, "the job's request is gone from the store"));
  } else if (auto request = decode_job_request(bytes.str); !request) {
    problem = encode_job_problem(request.error());
  } else {
    bytes = {};
    auto response = runner_(*request);
    if (!response) {
      problem = encode_job_problem(response.error());
    } else {
      status = "done";
      swatches = response->stats.swatches;
      output = encode_job_output(
          {std::move(response->body), std::move(response->content_type), response->headers});
    }
  }
  const long long end = now_ms();
  auto finished =
      redis.command({"EVAL", kFinish, "4", key, key + ":request", key + ":result", kIndex, status,
                     std::to_string(end), std::to_string(config_.ttl.count()), id, output, problem,
                     std::to_string(swatches), std::to_string(swatches),
                     std::to_string(end + config_.ttl.count() * 1000)});
  if (!finished.ok()) std::fprintf(stderr, "swatchd: job store: %s\n", finished.str.c_str());
  forget();
}

void RedisJobStore::renew_leases() {
  RedisClient redis(address_);
  const auto every = std::max(milliseconds(50), lease_ / 4);
  auto next = std::chrono::steady_clock::now();
  while (!stopping_) {
    std::this_thread::sleep_for(milliseconds(20));
    if (std::chrono::steady_clock::now() < next) continue;
    next = std::chrono::steady_clock::now() + every;
    std::vector<std::string> ids;
    {
      std::lock_guard lock(running_mu_);
      ids.assign(running_.begin(), running_.end());
    }
    const std::string until = std::to_string(now_ms() + lease_.count());
    for (const auto& id : ids) redis.command({"HSET", job_key(id), "lease", until});
  }
}

}  // namespace swatchd::server
