// Admission of renders: a counting semaphore with a bounded wait queue (RenderGate), and the
// RenderRunner that puts it in front of SwatchService::handle. At most max_active renders run,
// at most max_waiting wait (each at most max_wait); past that a request is answered Busy.
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>

#include "server/render_runner.hpp"

namespace swatchd::server {

class RenderGate {
 public:
  RenderGate(int max_active, int max_waiting, std::chrono::milliseconds max_wait);

  class Ticket {
   public:
    Ticket() = default;
    explicit Ticket(RenderGate* gate) : gate_(gate) {}
    Ticket(Ticket&& o) noexcept : gate_(o.gate_) { o.gate_ = nullptr; }
    Ticket& operator=(Ticket&& o) noexcept;
    Ticket(const Ticket&) = delete;
    Ticket& operator=(const Ticket&) = delete;
    ~Ticket() { release(); }
    explicit operator bool() const { return gate_ != nullptr; }
    void release();

   private:
    RenderGate* gate_ = nullptr;
  };

  // A held slot, or an empty ticket when the queue is full or the wait timed out.
  Ticket acquire();
  int active() const;
  int waiting() const;

 private:
  void release_slot();

  const int max_active_, max_waiting_;
  const std::chrono::milliseconds max_wait_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  int active_ = 0, waiting_ = 0;
};

// Renders on the calling thread once the gate admits it.
class GatedRunner final : public RenderRunner {
 public:
  GatedRunner(SwatchService& service, int max_active, int max_waiting,
              std::chrono::milliseconds max_wait)
      : service_(service), gate_(max_active, max_waiting, max_wait) {}

  api::Expected<SwatchResponse> run(const SwatchRequest& request) override {
    return run_with_progress(request, {});
  }
  api::Expected<SwatchResponse> run_with_progress(const SwatchRequest& request,
                                                  const RenderProgress& progress) override;
  RenderLoad load() const override { return {gate_.active(), gate_.waiting()}; }

 private:
  SwatchService& service_;
  RenderGate gate_;
};

}  // namespace swatchd::server
