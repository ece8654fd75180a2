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
const std::string kRunning = "swatchd:jobs:running";
const std::string kSizes = "swatchd:jobs:sizes";
const std::string kBytes = "swatchd:jobs:bytes";
const std::string kJobPrefix = "swatchd:job:";
constexpr long long kLiveScore = 1LL << 60;  // a job not finished yet never expires from the index
constexpr int kLeasesToFail = 2;             // a job whose replica dies twice fails

std::string job_key(std::string_view id) {
  return kJobPrefix + std::string(id);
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

// Sets the bytes a held job stores (sizes hash and their sum): a Lua helper every script that
// changes what a job stores starts with. KEYS[s], KEYS[b]: sizes, bytes.
constexpr const char* kResize = R"(
local function resize(sizes, bytes, id, n)
  local was = tonumber(redis.call('hget', sizes, id) or '0')
  if n > 0 then redis.call('hset', sizes, id, n) else redis.call('hdel', sizes, id) end
  if n ~= was then redis.call('incrby', bytes, n - was) end
end
)";

// KEYS: index, queue, job, request, sizes, bytes. ARGV: now, max_jobs, id, request bytes,
// live score, max_bytes, request size. {-1}: queued; {n, held}: refused, the jobs and bytes held.
constexpr const char* kSubmit = R"(
for _, old in ipairs(redis.call('zrangebyscore', KEYS[1], '-inf', ARGV[1])) do
  resize(KEYS[5], KEYS[6], old, 0)
end
redis.call('zremrangebyscore', KEYS[1], '-inf', ARGV[1])
local n = redis.call('zcard', KEYS[1])
local held = tonumber(redis.call('get', KEYS[6]) or '0')
if n >= tonumber(ARGV[2]) or held + tonumber(ARGV[7]) > tonumber(ARGV[6]) then
  return {n, held}
end
redis.call('hset', KEYS[3], 'status', 'queued', 'created', ARGV[1], 'done', 0, 'total', 0)
redis.call('set', KEYS[4], ARGV[4])
redis.call('zadd', KEYS[1], ARGV[5], ARGV[3])
resize(KEYS[5], KEYS[6], ARGV[3], tonumber(ARGV[7]))
redis.call('lpush', KEYS[2], ARGV[3])
return {-1})";

// KEYS: queue, running. ARGV: now, lease until, job key prefix, claim token. Pops queued ids
// until one is still queued (a cancelled one is skipped) and claims it: its id, or nil. One
// script, so no id is ever popped and then lost with a replica that dies before its claim.
constexpr const char* kClaimNext = R"(
for _ = 1, 64 do
  local id = redis.call('rpop', KEYS[1])
  if not id then return false end
  local key = ARGV[3] .. id
  if redis.call('hget', key, 'status') == 'queued' then
    redis.call('hset', key, 'status', 'running', 'started', ARGV[1], 'lease', ARGV[2],
               'owner', ARGV[4])
    redis.call('zadd', KEYS[2], ARGV[2], id)
    return id
  end
end
return false)";

// KEYS: job, running. ARGV: id, lease until, claim token. 0 when the job is no longer this
// claim's (finished, cancelled and gone, or requeued and claimed again).
constexpr const char* kRenew = R"(
if redis.call('hget', KEYS[1], 'status') ~= 'running' then return 0 end
if redis.call('hget', KEYS[1], 'owner') ~= ARGV[3] then return 0 end
redis.call('hset', KEYS[1], 'lease', ARGV[2])
redis.call('zadd', KEYS[2], ARGV[2], ARGV[1])
return 1)";

// KEYS: job. ARGV: claim token, done, total.
constexpr const char* kProgress = R"(
if redis.call('hget', KEYS[1], 'status') ~= 'running' then return 0 end
if redis.call('hget', KEYS[1], 'owner') ~= ARGV[1] then return 0 end
redis.call('hset', KEYS[1], 'done', ARGV[2], 'total', ARGV[3])
return 1)";

// KEYS: job, request, result, index, running, sizes, bytes. ARGV: status, now, ttl s, id,
// result, problem, done, total, expiry score, claim token, max bytes, too-big problem.
constexpr const char* kFinish = R"(
if redis.call('hget', KEYS[1], 'status') ~= 'running' then return 0 end
if redis.call('hget', KEYS[1], 'owner') ~= ARGV[10] then return 0 end
redis.call('del', KEYS[2])
redis.call('zrem', KEYS[5], ARGV[4])
local status = ARGV[1]
if redis.call('hget', KEYS[1], 'cancel') == '1' then status = 'cancelled' end
resize(KEYS[6], KEYS[7], ARGV[4], 0)
if status == 'done' then
  local held = tonumber(redis.call('get', KEYS[7]) or '0')
  if held + string.len(ARGV[5]) > tonumber(ARGV[11]) then
    status = 'failed'
    redis.call('hset', KEYS[1], 'problem', ARGV[12])
  else
    redis.call('hset', KEYS[1], 'done', ARGV[7], 'total', ARGV[8])
    redis.call('set', KEYS[3], ARGV[5], 'EX', ARGV[3])
    resize(KEYS[6], KEYS[7], ARGV[4], string.len(ARGV[5]))
  end
elseif status == 'failed' then
  redis.call('hset', KEYS[1], 'problem', ARGV[6])
end
redis.call('hset', KEYS[1], 'status', status, 'finished', ARGV[2])
redis.call('hdel', KEYS[1], 'owner', 'lease')
redis.call('expire', KEYS[1], ARGV[3])
redis.call('zadd', KEYS[4], ARGV[9], ARGV[4])
return 1)";

// KEYS: job, queue, request, index, sizes, bytes. ARGV: id, now, ttl s, expiry score. 0: unknown.
constexpr const char* kCancel = R"(
local s = redis.call('hget', KEYS[1], 'status')
if not s then return 0 end
if s == 'queued' then
  redis.call('hset', KEYS[1], 'status', 'cancelled', 'finished', ARGV[2])
  redis.call('lrem', KEYS[2], 0, ARGV[1])
  redis.call('del', KEYS[3])
  resize(KEYS[5], KEYS[6], ARGV[1], 0)
  redis.call('expire', KEYS[1], ARGV[3])
  redis.call('zadd', KEYS[4], ARGV[4], ARGV[1])
elseif s == 'running' then
  redis.call('hset', KEYS[1], 'cancel', '1')
end
return 1)";

// KEYS: job, request, index, running, queue, sizes, bytes. ARGV: now, problem, ttl s, id, expiry
// score, leases to fail. A running job whose lease ran out (its replica died) is queued again at
// the head of the queue, or, at its second lost lease (or when it was cancelled, or its request
// is gone), ends failed (cancelled). 0: nothing to do, 1: ended, 2: queued again.
constexpr const char* kExpireLease = R"(
if redis.call('hget', KEYS[1], 'status') ~= 'running' then
  redis.call('zrem', KEYS[4], ARGV[4])
  return 0
end
if tonumber(redis.call('hget', KEYS[1], 'lease') or '0') >= tonumber(ARGV[1]) then return 0 end
redis.call('zrem', KEYS[4], ARGV[4])
local lost = redis.call('hincrby', KEYS[1], 'leases_lost', 1)
local cancelled = redis.call('hget', KEYS[1], 'cancel') == '1'
redis.call('hdel', KEYS[1], 'owner', 'lease')
if not cancelled and lost < tonumber(ARGV[6]) and redis.call('exists', KEYS[2]) == 1 then
  redis.call('hset', KEYS[1], 'status', 'queued', 'done', 0, 'total', 0)
  redis.call('hdel', KEYS[1], 'started')
  redis.call('rpush', KEYS[5], ARGV[4])
  return 2
end
if cancelled then
  redis.call('hset', KEYS[1], 'status', 'cancelled', 'finished', ARGV[1])
else
  redis.call('hset', KEYS[1], 'status', 'failed', 'finished', ARGV[1], 'problem', ARGV[2])
end
redis.call('del', KEYS[2])
resize(KEYS[6], KEYS[7], ARGV[4], 0)
redis.call('expire', KEYS[1], ARGV[3])
redis.call('zadd', KEYS[3], ARGV[5], ARGV[4])
return 1)";

std::string with_resize(const char* script) {
  return std::string(kResize) + script;
}

std::optional<JobStatus> parse_status(const std::string& s) {
  for (JobStatus st : {JobStatus::Queued, JobStatus::Running, JobStatus::Done, JobStatus::Failed,
                       JobStatus::Cancelled})
    if (s == to_string(st)) return st;
  return std::nullopt;
}

}  // namespace

RedisJobStore::RedisJobStore(RedisAddress address, Runner runner, MemoryJobStoreConfig config,
                             std::function<bool()> can_render)
    : address_(std::move(address)),
      runner_(std::move(runner)),
      config_(config),
      can_render_(std::move(can_render)),
      front_(address_) {
  config_.lease = std::max(config_.lease, milliseconds(200));
  for (int i = 0; i < std::max(1, config_.threads); ++i) threads_.emplace_back([this] { work(); });
  threads_.emplace_back([this] { keep_leases(); });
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
  std::string bytes = encode_job_request(request);
  const std::string size = std::to_string(bytes.size());
  auto r = call({"EVAL", with_resize(kSubmit), "6", kIndex, kQueue, job_key(id),
                 job_key(id) + ":request", kSizes, kBytes, std::to_string(now),
                 std::to_string(config_.max_jobs), id, std::move(bytes), std::to_string(kLiveScore),
                 std::to_string(config_.max_bytes), size});
  if (!r.ok()) return unavailable(r.str);
  if (r.type != RedisReply::Type::Array || r.elements.empty())
    return unavailable("an unexpected answer to the submit script");
  if (r.elements[0].integer >= 0) {
    const long long jobs = r.elements[0].integer;
    const long long held = r.elements.size() > 1 ? r.elements[1].integer : 0;
    const bool full = jobs >= config_.max_jobs;
    auto e = api::make_error(
        api::ErrorCode::Busy,
        full ? "the job store holds " + std::to_string(jobs) + " jobs; its bound is " +
                   std::to_string(config_.max_jobs) + " jobs (--max-jobs, SWATCHD_MAX_JOBS)"
             : "the job store holds " + std::to_string(held) + " bytes and this job's " + size +
                   " would pass its bound of " + std::to_string(config_.max_bytes) +
                   " bytes (--max-job-bytes, SWATCHD_MAX_JOB_BYTES)");
    e.retry_after_s = 5;
    return e;
  }
  return id;
}

void RedisJobStore::expire_lease(RedisClient& redis, std::string_view id, long long now) {
  const auto problem = api::make_error(
      api::ErrorCode::WorkerCrashed,
      "the replicas running this job stopped before it finished, " + std::to_string(kLeasesToFail) +
          " times (their leases ran out); it is not queued again: submit it again");
  const std::string key = job_key(id);
  auto r = redis.command({"EVAL", with_resize(kExpireLease), "7", key, key + ":request", kIndex,
                          kRunning, kQueue, kSizes, kBytes, std::to_string(now),
                          encode_job_problem(problem), std::to_string(config_.ttl.count()),
                          std::string(id), std::to_string(now + config_.ttl.count() * 1000),
                          std::to_string(kLeasesToFail)});
  if (r.ok() && r.integer == 2)
    std::fprintf(stderr, "swatchd: job %.*s lost its replica (lease ran out): queued again\n",
                 int(id.size()), id.data());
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
      {
        std::lock_guard lock(front_mu_);
        expire_lease(front_, id, now);
      }
      continue;  // read it again: queued or failed now, or renewed meanwhile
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
  auto r = call({"EVAL", with_resize(kCancel), "6", key, kQueue, key + ":request", kIndex, kSizes,
                 kBytes, std::string(id), std::to_string(now), std::to_string(config_.ttl.count()),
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
    if (draining_ || (can_render_ && !can_render_())) {
      std::this_thread::sleep_for(milliseconds(100));
      continue;
    }
    const std::string token = new_job_id();  // this claim's: only it renews and finishes the job
    const long long now = now_ms();
    auto r = redis.command({"EVAL", kClaimNext, "2", kQueue, kRunning, std::to_string(now),
                            std::to_string(now + config_.lease.count()), kJobPrefix, token});
    const std::string id = r.ok() && r.type == RedisReply::Type::String ? r.str : std::string();
    if (!id.empty()) {
      std::lock_guard lock(running_mu_);
      running_[id] = token;
    }
    if (!r.ok()) {
      std::fprintf(stderr, "swatchd: job store: %s\n", r.str.c_str());
      std::this_thread::sleep_for(milliseconds(1000));
      continue;
    }
    if (id.empty()) {  // nothing queued: look again soon
      std::this_thread::sleep_for(milliseconds(50));
      continue;
    }
    run_one(redis, id, token);
    std::lock_guard lock(running_mu_);
    running_.erase(id);
  }
}

void RedisJobStore::run_one(RedisClient& redis, const std::string& id, const std::string& token) {
  const std::string key = job_key(id);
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
    auto response = runner_(*request, [&](int done, int total) {
      redis.command(
          {"EVAL", kProgress, "1", key, token, std::to_string(done), std::to_string(total)});
    });
    if (!response) {
      problem = encode_job_problem(response.error());
    } else {
      status = "done";
      swatches = response->stats.swatches;
      output = encode_job_output(
          {std::move(response->body), std::move(response->content_type), response->headers});
    }
  }
  const std::string too_big = encode_job_problem(api::make_error(
      api::ErrorCode::LimitExceeded,
      "the result (" + std::to_string(output.size()) +
          " bytes) does not fit in the job store (--max-job-bytes, SWATCHD_MAX_JOB_BYTES)"));
  const long long end = now_ms();
  auto finished = redis.command({"EVAL",
                                 with_resize(kFinish),
                                 "7",
                                 key,
                                 key + ":request",
                                 key + ":result",
                                 kIndex,
                                 kRunning,
                                 kSizes,
                                 kBytes,
                                 status,
                                 std::to_string(end),
                                 std::to_string(config_.ttl.count()),
                                 id,
                                 output,
                                 problem,
                                 std::to_string(swatches),
                                 std::to_string(swatches),
                                 std::to_string(end + config_.ttl.count() * 1000),
                                 token,
                                 std::to_string(config_.max_bytes),
                                 too_big});
  if (!finished.ok()) std::fprintf(stderr, "swatchd: job store: %s\n", finished.str.c_str());
}

void RedisJobStore::keep_leases() {
  RedisClient redis(address_);
  const auto every = std::max(milliseconds(50), config_.lease / 4);
  auto next = std::chrono::steady_clock::now();
  while (!stopping_) {
    std::this_thread::sleep_for(milliseconds(20));
    if (std::chrono::steady_clock::now() < next) continue;
    next = std::chrono::steady_clock::now() + every;
    std::vector<std::pair<std::string, std::string>> mine;
    {
      std::lock_guard lock(running_mu_);
      mine.assign(running_.begin(), running_.end());
    }
    const std::string until = std::to_string(now_ms() + config_.lease.count());
    for (const auto& [id, token] : mine)
      redis.command({"EVAL", kRenew, "2", job_key(id), kRunning, id, until, token});
    // Anyone's lease that ran out: that replica died (or stalled past its lease).
    const long long now = now_ms();
    auto lapsed = redis.command(
        {"ZRANGEBYSCORE", kRunning, "-inf", std::to_string(now - 1), "LIMIT", "0", "16"});
    if (lapsed.type != RedisReply::Type::Array) continue;
    for (const auto& e : lapsed.elements)
      if (plausible_id(e.str)) expire_lease(redis, e.str, now);
  }
}

}  // namespace swatchd::server
