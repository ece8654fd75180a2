#include "server/worker_pool.hpp"

#include <sched.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <optional>

#include "server/worker_process.hpp"
#include "server/worker_protocol.hpp"

namespace swatchd::server {

namespace {

std::string mib(std::uint64_t bytes) {
  return std::to_string((bytes + (1u << 19)) >> 20) + " MiB";
}

}  // namespace

int default_worker_count() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (::sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  return std::max(1, int(::sysconf(_SC_NPROCESSORS_ONLN)));
}

struct WorkerPoolRenderer::Slot {
  enum class State { Starting, Idle, Busy, Dead };
  State state = State::Starting;
  WorkerProcess process;
  std::thread thread;
  std::string cut;  // set by cut_busy: why the render was ended
};

WorkerPoolRenderer::WorkerPoolRenderer(WorkerPoolConfig config) : config_(std::move(config)) {
  std::lock_guard lock(mutex_);
  for (int i = 0; i < std::max(1, config_.workers); ++i) slots_.push_back(std::make_unique<Slot>());
  // Each supervisor spawns its own worker: PR_SET_PDEATHSIG in the worker follows the thread
  // that started it, and these threads live as long as the pool.
  for (auto& s : slots_) s->thread = std::thread([this, slot = s.get()] { supervise(*slot); });
}

WorkerPoolRenderer::~WorkerPoolRenderer() {
  {
    std::unique_lock lock(mutex_);
    cv_.wait(lock, [&] {
      return std::none_of(slots_.begin(), slots_.end(),
                          [](const auto& s) { return s->state == Slot::State::Busy; });
    });
    stopping_ = true;
  }
  cv_.notify_all();
  for (auto& s : slots_) s->thread.join();
}

// Start (and restart) one worker until the pool stops.
void WorkerPoolRenderer::supervise(Slot& slot) {
  auto backoff = std::chrono::milliseconds(250);
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    if (!start(slot, lock)) {
      // A worker that cannot start (no device, a bad command) is retried, ever more slowly.
      cv_.wait_for(lock, backoff, [&] { return stopping_; });
      backoff = std::min(backoff * 2, config_.restart_backoff_max);
      continue;
    }
    backoff = std::chrono::milliseconds(250);
    cv_.wait(lock, [&] { return stopping_ || slot.state == Slot::State::Dead; });
  }
  if (slot.process.pid > 0) {
    const WorkerProcess p = slot.process;
    slot.process = {};
    lock.unlock();
    ::close(p.fd);         // an idle worker sees the socket close and exits by itself ...
    kill_and_reap(p.pid);  // ... but a stuck one is not waited for
  }
}

// Spawns the worker and waits for its Hello (unlocked meanwhile). True once it is Idle.
bool WorkerPoolRenderer::start(Slot& slot, std::unique_lock<std::mutex>& lock) {
  slot.state = Slot::State::Starting;
  lock.unlock();
  auto process = spawn_worker(config_.command, config_.environment);
  std::string failure;
  wire::Hello hello;
  if (!process) {
    failure = process.error().detail;
  } else {
    ReceivedFrame frame;
    const auto stop_check = [&] {
      std::lock_guard l(mutex_);
      return !stopping_;
    };
    const IoOutcome in = receive_frame(process->fd, std::uint64_t(1) << 20,
                                       Clock::now() + config_.startup_timeout, frame, stop_check);
    if (in.ok() && frame.header.type == wire::MessageType::Hello) {
      if (auto h = wire::decode_hello(frame.payload))
        hello = std::move(*h);
      else
        failure = h.error().detail;
    } else if (in.status == IoStatus::Timeout) {
      failure = "no Hello within the start-up timeout of " +
                std::to_string(config_.startup_timeout.count()) + " ms";
    } else if (in.status != IoStatus::Aborted) {
      failure = "it ended during start-up";
    }
    if (failure.empty() && !hello.ok) failure = hello.error.detail;
    if (!failure.empty() || in.status == IoStatus::Aborted) {
      const std::string how = kill_and_reap(process->pid);
      ::close(process->fd);
      if (in.status == IoStatus::Closed) failure += " (" + how + ")";
    }
  }
  lock.lock();
  ++stats_.spawned;
  if (stopping_) return false;
  if (!failure.empty()) {
    ++stats_.start_failures;
    start_error_ = "a render worker could not start: " + failure;
    std::fprintf(stderr, "swatchd: %s\n", start_error_.c_str());
    slot.state = Slot::State::Dead;
    cv_.notify_all();
    return false;
  }
  slot.process = *process;
  slot.state = Slot::State::Idle;
  std::fprintf(stderr, "swatchd: render worker %d ready\n", int(process->pid));
  if (device_.device_name.empty()) {
    device_ = hello.device;
    environments_ = hello.environments;
  }
  start_error_.clear();
  cv_.notify_all();
  return true;
}

api::Expected<compute::RenderResult> WorkerPoolRenderer::render(const compute::RenderBatch& batch) {
  return render(batch, Clock::now() + config_.render_deadline);
}

api::Expected<compute::RenderResult> WorkerPoolRenderer::render(const compute::RenderBatch& batch,
                                                                Clock::time_point deadline) {
  Slot* slot = nullptr;
  {
    std::unique_lock lock(mutex_);
    const auto idle = [&] {
      for (auto& s : slots_)
        if (s->state == Slot::State::Idle) return s.get();
      return static_cast<Slot*>(nullptr);
    };
    const auto any_up = [&] {
      return std::any_of(slots_.begin(), slots_.end(), [](const auto& s) {
        return s->state == Slot::State::Idle || s->state == Slot::State::Busy;
      });
    };
    cv_.wait_until(lock, deadline, [&] {
      return stopping_ || idle() != nullptr || (!any_up() && !start_error_.empty());
    });
    slot = idle();
    if (!slot) {
      if (stopping_)
        return api::make_error(api::ErrorCode::NotReady, "the render workers are stopping");
      if (!start_error_.empty() && !any_up())
        return api::make_error(api::ErrorCode::NotReady,
                               "no render worker is ready; " + start_error_);
      return api::make_error(api::ErrorCode::DeadlineExceeded,
                             "no render worker became free before the render deadline");
    }
    slot->state = Slot::State::Busy;
    slot->cut.clear();
  }
  return exchange(*slot, batch, deadline);
}

// A worker stops a render by itself before a dispatch that would end past the deadline and
// answers DeadlineExceeded (compute::RenderBatch::deadline); this is how long its answer may
// take to arrive before the worker is taken for hung and killed.
constexpr std::chrono::milliseconds kReplyGrace{20};

// One request on one busy worker: send, wait (watching its memory), read the reply.
api::Expected<compute::RenderResult> WorkerPoolRenderer::exchange(Slot& slot,
                                                                  const compute::RenderBatch& batch,
                                                                  Clock::time_point deadline) {
  const pid_t pid = slot.process.pid;
  std::uint64_t id = 0;
  {
    std::lock_guard lock(mutex_);
    id = next_id_++;
  }
  std::uint64_t peak = 0;
  const auto within_memory = [&] {
    if (config_.memory_limit_bytes == 0) return true;
    peak = std::max(peak, resident_bytes(pid));
    return peak <= config_.memory_limit_bytes;
  };
  const std::string frame =
      wire::encode_frame(wire::MessageType::Render, wire::encode_render(id, batch, deadline));
  IoOutcome io = send_frame(slot.process.fd, frame, deadline, within_memory);
  ReceivedFrame reply_frame;
  if (io.ok())
    io = receive_frame(slot.process.fd, config_.max_reply_bytes, deadline + kReplyGrace,
                       reply_frame, within_memory);
  std::optional<wire::Reply> reply;
  if (io.ok()) {
    auto decoded = wire::decode_reply(reply_frame.payload);
    if (decoded && decoded->id == id && reply_frame.header.type == wire::MessageType::Reply)
      reply = std::move(*decoded);
    else
      io = {IoStatus::Broken, decoded ? "a reply to another request" : decoded.error().detail};
  }
  if (reply) {
    // A worker that grew past the limit while rendering is replaced after answering.
    if (!within_memory()) {
      end_worker(slot);
      std::lock_guard lock(mutex_);
      ++stats_.memory_kills;
      retire(slot);
    } else {
      std::lock_guard lock(mutex_);
      slot.state = Slot::State::Idle;
      cv_.notify_all();
    }
    if (!reply->ok) return reply->error;
    return std::move(reply->result);
  }

  const std::string how = end_worker(slot);
  std::lock_guard lock(mutex_);
  retire(slot);
  if (!slot.cut.empty()) return api::make_error(api::ErrorCode::NotReady, slot.cut);
  const std::string restarted = "; the worker was stopped and is being restarted";
  if (io.status == IoStatus::Timeout) {
    ++stats_.deadline_kills;
    return api::make_error(api::ErrorCode::DeadlineExceeded,
                           "the render did not finish before its deadline (the server maximum "
                           "is --render-deadline-ms / SWATCHD_RENDER_DEADLINE_MS = " +
                               std::to_string(config_.render_deadline.count()) + " ms)" +
                               restarted);
  }
  if (io.status == IoStatus::Aborted) {
    ++stats_.memory_kills;
    return api::make_error(api::ErrorCode::WorkerMemoryLimit,
                           "the render worker's resident memory reached " + mib(peak) +
                               ", over the limit of " + mib(config_.memory_limit_bytes) +
                               " (--worker-memory-mb / SWATCHD_WORKER_MEMORY_MB)" + restarted);
  }
  ++stats_.crashed;
  return api::make_error(api::ErrorCode::WorkerCrashed,
                         "the render worker (pid " + std::to_string(pid) +
                             ") failed while rendering this request: " +
                             (io.status == IoStatus::Broken ? io.detail + "; it was " : "it was ") +
                             how + "; it is being restarted, other requests are unaffected");
}

std::string WorkerPoolRenderer::end_worker(Slot& slot) {
  const std::string how = kill_and_reap(slot.process.pid);
  ::close(slot.process.fd);
  return how;
}

void WorkerPoolRenderer::retire(Slot& slot) {
  slot.process = {};
  slot.state = Slot::State::Dead;
  cv_.notify_all();
}

int WorkerPoolRenderer::cut_busy(const std::string& reason) {
  std::lock_guard lock(mutex_);
  int n = 0;
  for (auto& s : slots_) {
    if (s->state != Slot::State::Busy || s->process.pid <= 0) continue;
    s->cut = reason;
    ::kill(s->process.pid, SIGKILL);  // exchange() sees the socket close, reaps and answers
    ++n;
  }
  return n;
}

compute::DeviceInfo WorkerPoolRenderer::device_info() const {
  std::lock_guard lock(mutex_);
  return device_;
}

std::vector<std::string> WorkerPoolRenderer::builtin_environments() const {
  std::lock_guard lock(mutex_);
  return environments_;
}

bool WorkerPoolRenderer::ready() const {
  std::lock_guard lock(mutex_);
  return std::any_of(slots_.begin(), slots_.end(), [](const auto& s) {
    return s->state == Slot::State::Idle || s->state == Slot::State::Busy;
  });
}

bool WorkerPoolRenderer::wait_ready(std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  return cv_.wait_for(lock, timeout, [&] {
    return std::any_of(slots_.begin(), slots_.end(), [](const auto& s) {
      return s->state == Slot::State::Idle || s->state == Slot::State::Busy;
    });
  });
}

WorkerPoolRenderer::Stats WorkerPoolRenderer::stats() const {
  std::lock_guard lock(mutex_);
  Stats s = stats_;
  for (const auto& slot : slots_) {
    s.ready += slot->state == Slot::State::Idle || slot->state == Slot::State::Busy;
    s.busy += slot->state == Slot::State::Busy;
  }
  return s;
}

std::vector<int> WorkerPoolRenderer::worker_pids() const {
  std::lock_guard lock(mutex_);
  std::vector<int> out;
  for (const auto& s : slots_)
    if (s->state == Slot::State::Idle || s->state == Slot::State::Busy)
      out.push_back(s->process.pid);
  return out;
}

std::vector<int> WorkerPoolRenderer::busy_worker_pids() const {
  std::lock_guard lock(mutex_);
  std::vector<int> out;
  for (const auto& s : slots_)
    if (s->state == Slot::State::Busy) out.push_back(s->process.pid);
  return out;
}

}  // namespace swatchd::server
