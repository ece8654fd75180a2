// A compute::Renderer without Vulkan for the server tests: every swatch is a flat disc of the
// material's base colour on transparent black. It can be told to block inside render() until
// released (to hold the single render slot), to let some renders through and hold the next
// one, or to fail with a given error.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "compute/renderer.hpp"

namespace swatchd::testkit {

class FakeRenderer final : public compute::Renderer {
 public:
  api::Expected<compute::RenderResult> render(const compute::RenderBatch& batch) override {
    {
      std::unique_lock lock(mutex_);
      const int mine = ++entered_;
      cv_.notify_all();
      cv_.wait(lock, [&] { return !blocking_ && (hold_from_ == 0 || mine < hold_from_); });
      if (fail_with_) return *fail_with_;
      if (throw_what_) throw std::runtime_error(*throw_what_);
    }
    compute::RenderResult result;
    const int n = std::max(1, batch.settings.size);
    for (const compute::SwatchJob& job : batch.jobs) {
      compute::LinearImage linear{n, n, std::vector<float>(std::size_t(n) * n * 4, 0.0f)};
      compute::DisplayImage display{n, n, std::vector<std::uint8_t>(std::size_t(n) * n * 4, 0)};
      const auto& c = job.material.base_color;
      for (int y = 0; y < n; ++y) {
        for (int x = 0; x < n; ++x) {
          const double dx = (x + 0.5) / n * 2 - 1, dy = (y + 0.5) / n * 2 - 1;
          if (dx * dx + dy * dy > 1) continue;
          const std::size_t i = (std::size_t(y) * n + x) * 4;
          for (int k = 0; k < 3; ++k) {
            linear.rgba[i + k] = c[k];
            display.rgba[i + k] = static_cast<std::uint8_t>(
                std::lround(255 * std::clamp(static_cast<double>(c[k]), 0.0, 1.0)));
          }
          linear.rgba[i + 3] = 1.0f;
          display.rgba[i + 3] = 255;
        }
      }
      result.linear.push_back(std::move(linear));
      if (batch.settings.want_display) result.display.push_back(std::move(display));
    }
    result.render_ms = 0.25;
    result.tonemap_ms = 0.05;
    result.dispatches = static_cast<int>(batch.jobs.size());
    {
      std::lock_guard lock(mutex_);
      ++completed_;
    }
    return result;
  }

  compute::DeviceInfo device_info() const override {
    compute::DeviceInfo info;
    info.device_name = "fake renderer";
    info.driver_name = "none";
    info.api_version = "1.3.0";
    return info;
  }

  std::vector<std::string> builtin_environments() const override {
    return {"studio", "neutral", "white"};
  }

  // render() waits until unblock() once this is called.
  void block() {
    std::lock_guard lock(mutex_);
    blocking_ = true;
  }
  // The first n - 1 render() calls run; the n-th and later wait until unblock().
  void hold_from(int n) {
    std::lock_guard lock(mutex_);
    hold_from_ = n;
  }
  void unblock() {
    {
      std::lock_guard lock(mutex_);
      blocking_ = false;
      hold_from_ = 0;
    }
    cv_.notify_all();
  }
  // Waits until `count` render() calls have started.
  bool wait_entered(int count, std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    std::unique_lock lock(mutex_);
    return cv_.wait_for(lock, timeout, [&] { return entered_ >= count; });
  }
  void fail_with(api::ApiError error) {
    std::lock_guard lock(mutex_);
    fail_with_ = std::move(error);
  }
  // render() throws std::runtime_error(what): the exception path of the server.
  void throw_on_render(std::string what) {
    std::lock_guard lock(mutex_);
    throw_what_ = std::move(what);
  }
  int entered() const {
    std::lock_guard lock(mutex_);
    return entered_;
  }
  int completed() const {
    std::lock_guard lock(mutex_);
    return completed_;
  }

 private:
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  bool blocking_ = false;
  int hold_from_ = 0;
  int entered_ = 0, completed_ = 0;
  std::optional<api::ApiError> fail_with_;
  std::optional<std::string> throw_what_;
};

}  // namespace swatchd::testkit
