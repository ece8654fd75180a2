// Async jobs (POST /v1/jobs, issue 12): what the routes need from a job store, whatever holds
// it. The in-memory store (server/memory_job_store.hpp) serves one process; a shared backend
// (Redis: a list of queued ids, the state as a hash, the result with a TTL) fits behind the same
// calls so that any replica can answer a poll.
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "api/error.hpp"
#include "server/swatch_service.hpp"

namespace swatchd::server {

enum class JobStatus { Queued, Running, Done, Failed, Cancelled };
const char* to_string(JobStatus status);  // "queued", ...

struct JobState {
  std::string id;
  JobStatus status = JobStatus::Queued;
  // Swatches rendered so far, and of how many: the total is known once the job starts rendering
  // (server/swatch_service.hpp's RenderProgress says how done counts up).
  int swatches_done = 0, swatches_total = 0;
  std::chrono::system_clock::time_point created, started, finished;  // unset: epoch
  std::optional<api::ApiError> problem;                              // Failed: why
};

// Exactly what POST /v1/swatches answers for the same request.
struct JobOutput {
  std::string body, content_type;
  std::vector<std::pair<std::string, std::string>> headers;
};

class JobStore {
 public:
  virtual ~JobStore() = default;
  // Queues the request; its id (unguessable: 128 random bits, hex), or Busy when the store holds
  // its bound of jobs or bytes.
  virtual api::Expected<std::string> submit(SwatchRequest request) = 0;
  virtual std::optional<JobState> state(std::string_view id) = 0;    // nullopt: unknown or expired
  virtual std::optional<JobOutput> result(std::string_view id) = 0;  // Done jobs only
  // Cancels a queued job at once; a running one ends Cancelled and its output is dropped.
  // False when the id is unknown.
  virtual bool cancel(std::string_view id) = 0;
  // Jobs this process has queued or running (the drain waits for them).
  virtual int active() = 0;
  // The server drains: a shared store stops taking queued jobs (other replicas run them); the
  // in-memory one still runs its own.
  virtual void drain() {}
};

}  // namespace swatchd::server
