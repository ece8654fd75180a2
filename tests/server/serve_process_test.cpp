// `swatchd serve` as a real process: renders go through the scheduler to worker processes (the
// HTTP process never loads the Vulkan driver), /readyz asks the pool, and SIGTERM drains: /readyz
// and new renders turn 503 at once, the render in flight finishes within the grace, exit 0.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>
#include <sstream>
#include <string>
#include <vector>

#include "serve_process.hpp"

namespace {

using namespace std::chrono_literals;
using swatchd::testkit::kRedGltf;
using swatchd::testkit::ServeProcess;

// A render that must outlast a 300 ms drain grace once it runs in a worker: one Monte Carlo
// swatch of 1024 samples, about 2.5 s on lavapipe here on an idle 2-core machine (256 samples
// took 0.6 s once start-up and the kernels got faster, and finished inside the grace).
constexpr const char* kSlowQuery = "/v1/swatches?size=64&integrator=monte-carlo&samples=1024";

std::string maps_of(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/maps");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

httplib::Result post(const ServeProcess& s, const std::string& target) {
  return s.client()->Post(target.c_str(), kRedGltf, "model/gltf+json");
}

// The value of an unlabelled series ("name value") in a /metrics scrape; -1 when it is absent.
double series(const std::string& scrape, const std::string& name) {
  std::istringstream in(scrape);
  for (std::string line; std::getline(in, line);)
    if (line.compare(0, name.size() + 1, name + " ") == 0)
      return std::stod(line.substr(name.size()));
  return -1;
}

// Waits until a render runs in a worker (the scheduler's gauge in /metrics), up to 60 s: a
// fixed sleep was too short under a sanitizer, where the request may still be in the HTTP
// process when the test sends SIGTERM.
bool wait_render_in_flight(const ServeProcess& s) {
  const auto end = std::chrono::steady_clock::now() + 60s;
  while (std::chrono::steady_clock::now() < end) {
    auto r = s.client(5)->Get("/metrics");
    if (r && r->status == 200 && series(r->body, "swatchd_renders_in_flight") >= 1) return true;
    std::this_thread::sleep_for(20ms);
  }
  return false;
}

TEST(ServeProcess, RendersInAWorkerAndTheHttpProcessLoadsNoVulkanDriver) {
  ServeProcess serve({"--workers", "1"});
  ASSERT_GT(serve.wait_for_port(), 0) << serve.log();
  ASSERT_TRUE(serve.wait_ready()) << serve.log();
  auto r = post(serve, "/v1/swatches?size=32");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(r->get_header_value("Content-Type"), "image/png");
  EXPECT_NE(serve.log().find("(1 render workers,"), std::string::npos) << serve.log();
  const std::string maps = maps_of(serve.pid());
  ASSERT_FALSE(maps.empty());
  EXPECT_EQ(maps.find("libvulkan"), std::string::npos) << "the HTTP process mapped Vulkan";
}

// Each worker is told its effective resident cap (it bounds its idle device buffers by it,
// compute/renderer.hpp), and its lavapipe threads.
TEST(ServeProcess, WorkersGetTheirMemoryCapAndThreadsInTheirEnvironment) {
  ServeProcess serve({"--workers", "1", "--worker-memory-mb", "300"});
  ASSERT_GT(serve.wait_for_port(), 0) << serve.log();
  ASSERT_TRUE(serve.wait_ready()) << serve.log();
  int worker = 0;  // a child of whichever of serve's threads started it
  for (const auto& task :
       std::filesystem::directory_iterator("/proc/" + std::to_string(serve.pid()) + "/task")) {
    std::ifstream children(task.path() / "children");
    if (children >> worker) break;
  }
  ASSERT_GT(worker, 0) << "no worker process";
  std::ifstream environ("/proc/" + std::to_string(worker) + "/environ");
  std::string entry;
  std::vector<std::string> vars;
  while (std::getline(environ, entry, '\0')) vars.push_back(entry);
  EXPECT_NE(std::find(vars.begin(), vars.end(), "SWATCHD_WORKER_MEMORY_MB=300"), vars.end());
  EXPECT_TRUE(std::any_of(vars.begin(), vars.end(),
                          [](const std::string& v) { return v.rfind("LP_NUM_THREADS=", 0) == 0; }));
}

TEST(ServeProcess, SigtermTurnsReadyzAndNewRendersTo503AndFinishesTheRenderInFlight) {
  ServeProcess serve({"--workers", "1", "--drain-grace-ms", "60000"});
  ASSERT_GT(serve.wait_for_port(), 0) << serve.log();
  ASSERT_TRUE(serve.wait_ready()) << serve.log();
  auto slow = std::async(std::launch::async, [&] { return post(serve, kSlowQuery); });
  ASSERT_TRUE(wait_render_in_flight(serve)) << serve.log();
  ASSERT_EQ(slow.wait_for(0s), std::future_status::timeout) << "the slow render was not slow";
  ASSERT_EQ(::kill(serve.pid(), SIGTERM), 0);
  std::this_thread::sleep_for(100ms);
  auto ready = serve.client(5)->Get("/readyz");
  ASSERT_TRUE(ready);
  EXPECT_EQ(ready->status, 503);
  auto refused = post(serve, "/v1/swatches?size=32");
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 503);
  EXPECT_NE(refused->body.find("\"not_ready\""), std::string::npos) << refused->body;
  EXPECT_FALSE(refused->get_header_value("Retry-After").empty());
  EXPECT_EQ(serve.wait_exit(0ms), -1) << "exited with a render in flight";
  auto done = slow.get();
  ASSERT_TRUE(done) << "the render in flight got no answer";
  EXPECT_EQ(done->status, 200) << done->body;
  const int status = serve.wait_exit(30s);
  ASSERT_NE(status, -1) << "still running after the drain";
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status << serve.log();
}

TEST(ServeProcess, SigtermPastTheGraceAnswersTheRenderInFlight503AndExitsZero) {
  ServeProcess serve({"--workers", "1", "--drain-grace-ms", "300"});
  ASSERT_GT(serve.wait_for_port(), 0) << serve.log();
  ASSERT_TRUE(serve.wait_ready()) << serve.log();
  auto slow = std::async(std::launch::async, [&] { return post(serve, kSlowQuery); });
  ASSERT_TRUE(wait_render_in_flight(serve)) << serve.log();
  ASSERT_EQ(slow.wait_for(0s), std::future_status::timeout) << "the slow render was not slow";
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(::kill(serve.pid(), SIGTERM), 0);
  auto cut = slow.get();
  ASSERT_TRUE(cut) << "the render in flight got no answer";
  EXPECT_EQ(cut->status, 503) << cut->body;
  EXPECT_NE(cut->body.find("drain grace"), std::string::npos) << cut->body;
  EXPECT_FALSE(cut->get_header_value("Retry-After").empty());
  const int status = serve.wait_exit(10s);
  ASSERT_NE(status, -1) << "still running after the grace";
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 5s);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status << serve.log();
}

// The status of a job ("" when the server did not answer).
std::string job_status(const ServeProcess& s, const std::string& location) {
  auto r = s.client(5)->Get(location.c_str());
  if (!r || r->status != 200) return "";
  const auto at = r->body.find("\"status\":\"");
  return at == std::string::npos ? ""
                                 : r->body.substr(at + 10, r->body.find('"', at + 10) - at - 10);
}

// A job still queued in the job store when SIGTERM comes is no render yet: the drain waits for
// it too. One job thread: the second job waits in the store while the first renders.
TEST(ServeProcess, SigtermRunsTheQueuedAndRunningJobsBeforeItStops) {
  ServeProcess serve({"--workers", "1", "--job-threads", "1", "--drain-grace-ms", "60000"});
  ASSERT_GT(serve.wait_for_port(), 0) << serve.log();
  ASSERT_TRUE(serve.wait_ready()) << serve.log();
  std::string location[2];
  for (int i = 0; i < 2; ++i) {  // two seeds: two renders, not a result cache hit
    const std::string target =
        "/v1/jobs?size=64&integrator=monte-carlo&samples=256&seed=" + std::to_string(i + 1);
    auto r = serve.client()->Post(target.c_str(), kRedGltf, "model/gltf+json");
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 202) << r->body;
    location[i] = r->get_header_value("Location");
  }
  for (int i = 0; i < 200 && job_status(serve, location[0]) == "queued"; ++i)
    std::this_thread::sleep_for(10ms);
  ASSERT_EQ(job_status(serve, location[0]), "running");
  ASSERT_EQ(job_status(serve, location[1]), "queued");
  ASSERT_EQ(::kill(serve.pid(), SIGTERM), 0);
  std::this_thread::sleep_for(100ms);
  auto refused = serve.client(5)->Post("/v1/jobs?size=32", kRedGltf, "model/gltf+json");
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 503);
  EXPECT_NE(refused->body.find("\"not_ready\""), std::string::npos) << refused->body;
  // The second job starts once the first is done, while the server drains.
  bool second_ran = false;
  const auto end = std::chrono::steady_clock::now() + 60s;
  while (!second_ran && std::chrono::steady_clock::now() < end && !serve.exited()) {
    second_ran = job_status(serve, location[1]) == "running";
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_TRUE(second_ran) << "the queued job never ran during the drain\n" << serve.log();
  const int status = serve.wait_exit(60s);
  ASSERT_NE(status, -1) << "still running after the drain";
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status << serve.log();
  EXPECT_EQ(serve.log().find("cutting"), std::string::npos) << serve.log();
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// The deadline cuts the render in its worker (SIGKILL: a dispatch cannot be cancelled); the
// answer comes at the deadline, and the other worker renders the next request at once.
// The worker stops a Monte Carlo render itself, between two of its short dispatches, before one
// that would end past the deadline: the answer comes by the deadline and the worker stays (no
// SIGKILL, no restart), warm for the next request.
TEST(ServeProcess, TimeoutMsEndsASlowRenderWith503DeadlineExceededByTheDeadline) {
  ServeProcess serve({"--workers", "2"});
  ASSERT_GT(serve.wait_for_port(), 0) << serve.log();
  ASSERT_TRUE(serve.wait_workers(2)) << serve.log();
  ASSERT_EQ(post(serve, "/v1/swatches?size=32")->status, 200);  // warm
  // Compile the Monte Carlo variant on both workers first, so the deadline meets dispatches.
  for (int i = 0; i < 2; ++i)
    ASSERT_EQ(post(serve, "/v1/swatches?size=16&integrator=monte-carlo&samples=1&seed=" +
                              std::to_string(i + 7))
                  ->status,
              200);
  const auto t0 = std::chrono::steady_clock::now();
  // Seconds even at idle: 2048 samples at 64 x 64, in 256 dispatches of 8 samples.
  auto r = post(serve, "/v1/swatches?size=64&integrator=monte-carlo&samples=2048&timeout_ms=1500");
  const double ms = ms_since(t0);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 503) << r->body;
  EXPECT_NE(r->body.find("\"deadline_exceeded\""), std::string::npos) << r->body;
  EXPECT_NE(r->body.find("stopped after"), std::string::npos) << r->body;
  EXPECT_EQ(r->body.find("restarted"), std::string::npos) << "the worker was killed: " << r->body;
  EXPECT_FALSE(r->get_header_value("Retry-After").empty());
  EXPECT_GE(ms, 500) << "stopped long before its deadline";
  // By the deadline, plus HTTP on a loaded 2-core machine.
  EXPECT_LT(ms, 1500 + 300) << "answered " << ms - 1500 << " ms after the deadline";
  std::printf("timeout_ms=1500: answered after %.0f ms\n", ms);
  const auto t1 = std::chrono::steady_clock::now();
  auto next = post(serve, "/v1/swatches?size=32&seed=3");
  ASSERT_TRUE(next);
  EXPECT_EQ(next->status, 200) << next->body;
  std::printf("next preview: %.0f ms after the deadline's answer\n", ms_since(t1));
  // No worker was replaced: still the two that started.
  EXPECT_FALSE(serve.wait_workers(3, std::chrono::seconds(1))) << serve.log();
}

TEST(ServeProcess, TimeoutMsIsCappedByTheServersRenderDeadline) {
  ServeProcess serve({"--workers", "2", "--render-deadline-ms", "300"});
  ASSERT_GT(serve.wait_for_port(), 0) << serve.log();
  ASSERT_TRUE(serve.wait_ready()) << serve.log();
  const auto t0 = std::chrono::steady_clock::now();
  auto r = post(serve, std::string(kSlowQuery) + "&timeout_ms=3600000");
  const double ms = ms_since(t0);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 503) << r->body;
  EXPECT_NE(r->body.find("\"deadline_exceeded\""), std::string::npos) << r->body;
  EXPECT_LT(ms, 300 + 2000) << "the cap of 300 ms was not applied";
}

TEST(ServeProcess, ABusyQueueAnswers503WithTheSchedulersRetryAfter) {
  ServeProcess serve({"--workers", "1", "--max-queued", "0"});
  ASSERT_GT(serve.wait_for_port(), 0) << serve.log();
  ASSERT_TRUE(serve.wait_ready()) << serve.log();
  auto slow = std::async(std::launch::async, [&] { return post(serve, kSlowQuery); });
  ASSERT_TRUE(wait_render_in_flight(serve)) << serve.log();
  auto r = post(serve, "/v1/swatches?size=32");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 503) << r->body;
  EXPECT_NE(r->body.find("\"busy\""), std::string::npos) << r->body;
  EXPECT_NE(r->body.find("drain time"), std::string::npos) << r->body;
  const std::string retry = r->get_header_value("Retry-After");
  ASSERT_FALSE(retry.empty());
  EXPECT_GE(std::atoi(retry.c_str()), 1);
  EXPECT_EQ(r->get_header_value_count("Retry-After"), 1u);
  ASSERT_TRUE(slow.get());
}

// What the workers did reaches the HTTP process's /metrics: their compiles and the time taken,
// their environment cache's hits and misses, the scheduler's queue wait, and their memory.
TEST(ServeProcess, MetricsCountTheWorkersCompilesEnvironmentLookupsQueueWaitAndMemory) {
  ServeProcess serve({"--workers", "1"});
  ASSERT_GT(serve.wait_for_port(), 0) << serve.log();
  ASSERT_TRUE(serve.wait_ready()) << serve.log();
  auto c = serve.client();
  auto before = c->Get("/metrics");
  ASSERT_TRUE(before);
  ASSERT_EQ(before->status, 200);
  // A clearcoat material under the `sky` map: a variant and a prefiltered map no one has asked
  // for yet (start-up warms the plain variant under studio at most), then again.
  const std::string clearcoat =
      R"({"asset":{"version":"2.0"},"extensionsUsed":["KHR_materials_clearcoat"],)"
      R"("materials":[{"name":"coat","extensions":{"KHR_materials_clearcoat":)"
      R"({"clearcoatFactor":1}}}]})";
  // The second differs only in its PNG effort: a render again (no result cache hit), under
  // the same prefiltered map.
  for (int i = 0; i < 2; ++i) {
    const std::string target =
        "/v1/swatches?size=32&environment=sky&png_compression=" + std::to_string(i + 1);
    auto r = c->Post(target.c_str(), clearcoat, "model/gltf+json");
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200) << r->body;
  }
  auto after = c->Get("/metrics");
  ASSERT_TRUE(after);
  const std::string a = before->body, b = after->body;
  EXPECT_GE(
      series(b, "swatchd_variant_compiles_total") - series(a, "swatchd_variant_compiles_total"), 1)
      << b;
  EXPECT_GT(series(b, "swatchd_variant_compile_seconds_total"),
            series(a, "swatchd_variant_compile_seconds_total"));
  EXPECT_EQ(series(b, "swatchd_environment_cache_misses_total") -
                series(a, "swatchd_environment_cache_misses_total"),
            1);
  EXPECT_EQ(series(b, "swatchd_environment_cache_hits_total") -
                series(a, "swatchd_environment_cache_hits_total"),
            1);
  EXPECT_EQ(series(b, "swatchd_render_queue_wait_seconds_count") -
                series(a, "swatchd_render_queue_wait_seconds_count"),
            2);
  EXPECT_GT(series(b, "swatchd_render_queue_wait_seconds_sum"), 0) << "queue wait stayed 0";
  // A lavapipe worker holds tens of MB; the HTTP process's own figure is separate.
  EXPECT_GT(series(b, "swatchd_worker_resident_memory_bytes"), 20e6);
  EXPECT_GT(series(b, "process_resident_memory_bytes"), 0);
}

}  // namespace
