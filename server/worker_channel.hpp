// Frames of server/worker_protocol.hpp over a stream socket, with a deadline: the transport
// between the worker pool and a worker. Every call polls, so a peer that stops reading or
// writing (a hung or stopped worker) costs at most the deadline, and a tick callback lets the
// waiting side check the peer between polls (the pool samples the worker's memory there).
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "server/worker_protocol.hpp"

namespace swatchd::server {

using Clock = std::chrono::steady_clock;

enum class IoStatus {
  Ok,
  Closed,   // the peer closed the socket (or died) before a whole frame arrived
  Timeout,  // the deadline passed
  Aborted,  // the tick callback asked to stop
  Broken,   // a socket error, or a frame header that is not ours / over the size limit
};

struct IoOutcome {
  IoStatus status = IoStatus::Ok;
  std::string detail;  // for Broken: what was wrong
  bool ok() const { return status == IoStatus::Ok; }
};

// Called about every kTickInterval while a call waits; return false to abort it.
using Tick = std::function<bool()>;
inline constexpr std::chrono::milliseconds kTickInterval{20};

IoOutcome send_frame(int fd, std::string_view frame, Clock::time_point deadline,
                     const Tick& tick = {});

struct ReceivedFrame {
  wire::FrameHeader header;
  std::string payload;
};
// Reads one whole frame; a header whose length is over max_payload is Broken at once (the
// payload is never allocated from the header's word alone).
IoOutcome receive_frame(int fd, std::uint64_t max_payload, Clock::time_point deadline,
                        ReceivedFrame& out, const Tick& tick = {});

}  // namespace swatchd::server
