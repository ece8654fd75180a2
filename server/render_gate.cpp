#include "server/render_gate.hpp"

#include <algorithm>

namespace swatchd::server {

RenderGate::RenderGate(int max_active, int max_waiting, std::chrono::milliseconds max_wait)
    : max_active_(std::max(1, max_active)),
      max_waiting_(std::max(0, max_waiting)),
      max_wait_(max_wait) {}

RenderGate::Ticket& RenderGate::Ticket::operator=(Ticket&& o) noexcept {
  if (this != &o) {
    release();
    gate_ = o.gate_;
    o.gate_ = nullptr;
  }
  return *this;
}

void RenderGate::Ticket::release() {
  if (gate_ != nullptr) {
    gate_->release_slot();
    gate_ = nullptr;
  }
}

RenderGate::Ticket RenderGate::acquire() {
  std::unique_lock lock(mutex_);
  if (active_ < max_active_ && waiting_ == 0) {
    ++active_;
    return Ticket(this);
  }
  if (waiting_ >= max_waiting_) return Ticket();
  ++waiting_;
  const bool got = cv_.wait_for(lock, max_wait_, [&] { return active_ < max_active_; });
  --waiting_;
  if (!got) return Ticket();
  ++active_;
  return Ticket(this);
}

void RenderGate::release_slot() {
  {
    std::lock_guard lock(mutex_);
    --active_;
  }
  cv_.notify_one();
}

int RenderGate::active() const {
  std::lock_guard lock(mutex_);
  return active_;
}

int RenderGate::waiting() const {
  std::lock_guard lock(mutex_);
  return waiting_;
}

api::Expected<SwatchResponse> GatedRunner::run_with_progress(const SwatchRequest& request,
                                                             const RenderProgress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  RenderGate::Ticket ticket = gate_.acquire();
  if (!ticket) {
    return api::make_error(api::ErrorCode::Busy,
                           "the render queue is full; retry after Retry-After seconds");
  }
  const std::chrono::duration<double, std::milli> waited = std::chrono::steady_clock::now() - t0;
  // The ticket is released when the render is done.
  auto response = service_.handle(request, progress);
  if (response) response->timings.queue_ms += waited.count();
  return response;
}

}  // namespace swatchd::server
