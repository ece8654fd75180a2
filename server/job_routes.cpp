#include "server/job_routes.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <string>
#include <thread>

#include "server/etag.hpp"
#include "server/observer.hpp"

namespace swatchd::server {
namespace {

using api::ErrorCode;
using httplib::Request;
using httplib::Response;
using SystemClock = std::chrono::system_clock;

constexpr const char* kJobsPath = "/v1/jobs/";

// RFC 3339 UTC with milliseconds: "2026-12-20T16:40:00.123Z".
std::string timestamp(SystemClock::time_point t) {
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(t.time_since_epoch()).count();
  const std::time_t seconds = static_cast<std::time_t>(ms / 1000);
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char buf[40];
  const std::size_t n = std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  std::snprintf(buf + n, sizeof buf - n, ".%03dZ", static_cast<int>(ms % 1000));
  return buf;
}

// The id as it may be repeated in a problem's detail: ids this server issues are 32 hex digits;
// anything else that is short and plain is quoted, the rest only measured.
std::string named_id(const std::string& id) {
  const bool plain =
      id.size() <= 64 && std::all_of(id.begin(), id.end(), [](char ch) {
        return std::isalnum(static_cast<unsigned char>(ch)) != 0 || ch == '-' || ch == '_';
      });
  return plain ? "'" + id + "'" : "of " + std::to_string(id.size()) + " bytes";
}

void unknown_job(const RouteContext& c, Response& res, const std::string& id) {
  c.reply.error(res, api::make_error(ErrorCode::NotFound,
                                     "there is no job " + named_id(id) +
                                         ": it was never submitted here, or it finished and "
                                         "its time to live passed"));
}

bool have_store(const RouteContext& c, Response& res) {
  if (c.jobs != nullptr) return true;
  c.reply.error(res, api::make_error(ErrorCode::NotReady, "this server keeps no job store"));
  return false;
}

void handle_submit(const RouteContext& c, const Request& req, Response& res,
                   const httplib::ContentReader& reader) {
  if (!have_store(c, res)) return;
  auto request = read_swatch_request(c, req, res, reader);
  if (!request) return;
  // The options are checked now, so that a job only fails for what rendering finds.
  if (auto options = api::parse_options(request->params, c.service.config().limits); !options) {
    c.reply.error(res, options.error());
    return;
  }
  auto id = c.jobs->submit(std::move(*request));
  if (!id) {
    c.reply.error(res, id.error());
    return;
  }
  auto state = c.jobs->state(*id);
  JobState s = state ? *state : JobState{*id};
  c.reply.json(res, 202, job_json(s));
  res.set_header("Location", kJobsPath + *id);  // 32 hex digits of our own
}

void handle_status(const RouteContext& c, const Request& req, Response& res) {
  if (!have_store(c, res)) return;
  const std::string id = req.matches[1];
  auto state = c.jobs->state(id);
  if (!state) return unknown_job(c, res, id);
  c.reply.json(res, 200, job_json(*state));
}

void not_done(const RouteContext& c, Response& res, const JobState& s) {
  const bool cancelled = s.status == JobStatus::Cancelled;
  c.reply.problem(
      res, protocol_problem(409, cancelled ? "job_cancelled" : "job_not_done",
                            cancelled ? "the job was cancelled; it has no result"
                                      : std::string("the job is ") + to_string(s.status) +
                                            "; poll GET /v1/jobs/{id} until its status is done"));
  if (!cancelled) res.set_header("Retry-After", "1");
}

void handle_result(const RouteContext& c, const Request& req, Response& res) {
  if (!have_store(c, res)) return;
  const std::string id = req.matches[1];
  auto state = c.jobs->state(id);
  if (!state) return unknown_job(c, res, id);
  if (state->status == JobStatus::Failed && state->problem) {
    c.reply.error(res, *state->problem);  // what /v1/swatches would have answered
    return;
  }
  auto output = state->status == JobStatus::Done ? c.jobs->result(id) : std::nullopt;
  if (!output) return not_done(c, res, *state);
  std::string etag;
  for (const auto& [name, value] : output->headers)
    if (name == "ETag") etag = value;
  if (!etag.empty() && req.has_header("If-None-Match") &&
      if_none_match_matches(req.get_header_value("If-None-Match"), etag)) {
    res.status = 304;
    res.set_header("ETag", etag);
    res.set_header("Cache-Control", kResultCacheControl);
    return;
  }
  res.status = 200;
  for (const auto& [name, value] : output->headers) res.set_header(name, value);
  res.set_header("X-Content-Type-Options", "nosniff");
  res.set_header("Content-Type", output->content_type);
  res.body = std::move(output->body);
}

void handle_cancel(const RouteContext& c, const Request& req, Response& res) {
  if (!have_store(c, res)) return;
  const std::string id = req.matches[1];
  if (!c.jobs->cancel(id)) return unknown_job(c, res, id);
  res.status = 204;
  res.set_header("Cache-Control", "no-store");
}

void with_cache_headers(SwatchResponse& response, const std::optional<ResultProbe>& probe) {
  if (probe) {
    response.headers.emplace_back("ETag", probe->etag);
    response.headers.emplace_back("Cache-Control", kResultCacheControl);
  } else {
    response.headers.emplace_back("Cache-Control", "no-store");
  }
}

}  // namespace

nlohmann::json job_json(const JobState& s) {
  nlohmann::json j = {{"id", s.id}, {"status", to_string(s.status)}};
  nlohmann::json total = nullptr;
  if (s.swatches_total > 0) total = s.swatches_total;
  j["progress"] = {{"done", s.swatches_done}, {"total", total}};
  const SystemClock::time_point unset{};
  j["created"] = timestamp(s.created);
  if (s.started != unset) j["started"] = timestamp(s.started);
  if (s.finished != unset) j["finished"] = timestamp(s.finished);
  if (s.status == JobStatus::Done) j["result"] = kJobsPath + s.id + "/result";
  if (s.problem) j["problem"] = to_json(problem_from_error(*s.problem));
  return j;
}

JobRunner job_runner(RenderRunner& runner, CachedSwatches* results,
                     const std::atomic<bool>& stopping, Metrics* metrics) {
  return [&runner, results, &stopping, metrics](const SwatchRequest& request,
                                                const RenderProgress& progress) {
    const auto probe = results ? results->probe(request) : std::nullopt;
    if (probe) {
      if (auto hit = results->cache().get(probe->key)) {
        SwatchResponse r;
        r.body = std::move(hit->body);
        r.content_type = std::move(hit->content_type);
        r.headers = std::move(hit->headers);
        with_cache_headers(r, probe);
        return api::Expected<SwatchResponse>(std::move(r));
      }
    }
    auto response = runner.run_with_progress(request, progress);
    // A full render queue is no reason to fail a job that already waits in the job store.
    while (!response && response.error().code == ErrorCode::Busy && !stopping.load()) {
      const int wait_s = std::max(1, response.error().retry_after_s);
      std::this_thread::sleep_for(std::chrono::seconds(wait_s));
      response = runner.run_with_progress(request, progress);
    }
    if (!response) return response;
    if (metrics != nullptr) count_job_render(*metrics, *response);
    if (probe)
      results->cache().put(probe->key,
                           CachedResult{response->body, response->content_type, response->headers});
    with_cache_headers(*response, probe);
    return response;
  };
}

void install_job_routes(httplib::Server& svr, const RouteContext& context) {
  const RouteContext c = context;
  for (const Route& r : kRoutes) {
    const std::string path = r.path, pattern = route_regex(r);
    if (path == "/v1/jobs") {
      svr.Post(pattern,
               [c](const Request& req, Response& res, const httplib::ContentReader& reader) {
                 handle_submit(c, req, res, reader);
               });
    } else if (path == "/v1/jobs/{id}") {
      svr.Get(pattern, [c](const Request& req, Response& res) { handle_status(c, req, res); });
      svr.Delete(pattern, [c](const Request& req, Response& res) { handle_cancel(c, req, res); });
    } else if (path == "/v1/jobs/{id}/result") {
      svr.Get(pattern, [c](const Request& req, Response& res) { handle_result(c, req, res); });
    }
  }
}

}  // namespace swatchd::server
