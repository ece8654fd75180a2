// The async job routes (issue 12) over a JobStore (server/job_store.hpp):
//   POST   /v1/jobs              the query and body of POST /v1/swatches -> 202, Location:
//                                /v1/jobs/{id} and the job's status; 503 + Retry-After when the
//                                store is full (or the service stops), every other problem of
//                                the request (400, 413, 415, 422 options) at once
//   GET    /v1/jobs/{id}         the status: queued, running, done, failed or cancelled, the
//                                progress, the times, and the problem when failed
//   GET    /v1/jobs/{id}/result  done: exactly the bytes, Content-Type and ETag POST /v1/swatches
//                                answers (If-None-Match -> 304); failed: the job's problem, with
//                                the status /v1/swatches would have answered; queued or running:
//                                409 job_not_done + Retry-After; cancelled: 409 job_cancelled
//   DELETE /v1/jobs/{id}         204: a queued job never runs, a running one's result is dropped
// An id the store does not hold (never issued, expired) is 404 not_found naming it.
// job_runner is what the store runs a job with: the routes' RenderRunner (so the same admission,
// scheduler and limits as /v1/swatches), behind the result cache, waiting while it is busy.
#pragma once

#include <httplib.h>

#include <atomic>
#include <functional>

#include "server/job_store.hpp"
#include "server/metrics.hpp"
#include "server/render_runner.hpp"
#include "server/result_cache_http.hpp"
#include "server/routes.hpp"

namespace swatchd::server {

void install_job_routes(httplib::Server& svr, const RouteContext& context);

// The job's status document (GET /v1/jobs/{id}, and the body of the 202).
nlohmann::json job_json(const JobState& state);

using JobRunner =
    std::function<api::Expected<SwatchResponse>(const SwatchRequest&, const RenderProgress&)>;
// Runs a job like POST /v1/swatches would: a result cache hit is answered from the cache, a miss
// renders through `runner` and is stored; the response carries the ETag and Cache-Control of the
// /v1/swatches answer. A Busy runner is retried (after its Retry-After) until `stopping`.
// `results` may be nullptr (no cache, no ETag). A render's metrics (not a cache hit's) go to
// `metrics` (may be nullptr), as a /v1/swatches render's do. All outlive the runner.
JobRunner job_runner(RenderRunner& runner, CachedSwatches* results,
                     const std::atomic<bool>& stopping, Metrics* metrics);

}  // namespace swatchd::server
