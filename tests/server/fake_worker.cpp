// A render worker over the fake renderer (tests/server/fake_renderer.hpp), for the worker pool
// tests: no GPU. The first job's material name scripts how it misbehaves:
//   "sleep:MS"  render after MS milliseconds (time to signal it mid-render)
//   "crash"     abort() mid-render
//   "hang"      spin forever
//   "grow:MB"   touch MB mebibytes, hold them for 2 s, then render
// SWATCHD_FAKE_WORKER_FAIL=text makes it report that it could not create its renderer.
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "fake_renderer.hpp"
#include "server/worker_main.hpp"

namespace {

using namespace swatchd;

class ScriptedRenderer final : public compute::Renderer {
 public:
  api::Expected<compute::RenderResult> render(const compute::RenderBatch& batch) override {
    const std::string script = batch.jobs.empty() ? "" : batch.jobs.front().material.name;
    if (script.rfind("sleep:", 0) == 0)
      std::this_thread::sleep_for(std::chrono::milliseconds(std::atoi(script.c_str() + 6)));
    if (script == "crash") std::abort();
    if (script == "hang") {
      volatile bool forever = true;  // a volatile read each turn: a loop the compiler keeps
      while (forever) {
      }
    }
    if (script.rfind("grow:", 0) == 0) {
      std::vector<char> block(std::size_t(std::atoi(script.c_str() + 5)) << 20);
      std::memset(block.data(), 1, block.size());
      std::this_thread::sleep_for(std::chrono::seconds(2));
    }
    return fake_.render(batch);
  }
  compute::DeviceInfo device_info() const override { return fake_.device_info(); }
  std::vector<std::string> builtin_environments() const override {
    return fake_.builtin_environments();
  }

 private:
  testkit::FakeRenderer fake_;
};

}  // namespace

int main(int argc, char** argv) {
  return server::worker_main(argc, argv, []() -> api::Expected<std::unique_ptr<compute::Renderer>> {
    if (const char* why = std::getenv("SWATCHD_FAKE_WORKER_FAIL"))
      return api::make_error(api::ErrorCode::NotReady, why);
    return std::unique_ptr<compute::Renderer>(std::make_unique<ScriptedRenderer>());
  });
}
