// The messages between the HTTP process and its render workers (server/worker_pool.hpp), as
// bytes: a 16-byte frame header (magic "SWK1", version, type, payload length) and a payload that
// serialises a compute::RenderBatch, a compute::RenderResult or an api::ApiError field by field.
// Both ends are the same executable, so numbers are in host byte order. Decoding trusts nothing:
// every length and count is checked against the bytes left before anything is allocated, every
// enum against its range, and a frame longer than the caller's limit is refused from its header.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "api/error.hpp"
#include "compute/renderer.hpp"

namespace swatchd::server::wire {

inline constexpr std::uint32_t kMagic = 0x314b5753;  // "SWK1" in little-endian byte order
inline constexpr std::uint16_t kVersion = 4;
inline constexpr std::size_t kHeaderBytes = 16;

enum class MessageType : std::uint16_t {
  Hello = 1,   // worker -> pool, once: its device (or why it has none)
  Render = 2,  // pool -> worker: a batch to render
  Reply = 3,   // worker -> pool: the result of one Render
};

struct FrameHeader {
  MessageType type = MessageType::Hello;
  std::uint64_t length = 0;  // payload bytes after the header
};

// The header of a frame, checked: magic, version, a known type, length <= max_payload.
api::Expected<FrameHeader> decode_header(std::string_view bytes, std::uint64_t max_payload);
// Header + payload, ready to send.
std::string encode_frame(MessageType type, std::string_view payload);
// The frame's header alone, for a sender that writes a large payload after it without copying
// the two into one string (the worker's replies: their images).
std::string frame_header(MessageType type, std::uint64_t payload_bytes);

struct Hello {
  bool ok = false;
  int pid = 0;
  compute::DeviceInfo device;             // when ok
  std::vector<std::string> environments;  // when ok: Renderer::builtin_environments()
  api::ApiError error;                    // when !ok: why the worker has no renderer
};

struct RenderRequest {
  std::uint64_t id = 0;
  compute::RenderBatch batch;
};

struct Reply {
  std::uint64_t id = 0;
  bool ok = false;
  compute::RenderResult result;  // when ok
  api::ApiError error;           // when !ok
};

// Payloads (without the frame header).
std::string encode(const Hello& m);
std::string encode(const RenderRequest& m);
// The batch with `deadline` in place of its own (so the pool sends its deadline without a copy).
std::string encode_render(std::uint64_t id, const compute::RenderBatch& batch,
                          std::chrono::steady_clock::time_point deadline);
std::string encode(const Reply& m);
api::Expected<Hello> decode_hello(std::string_view payload);
api::Expected<RenderRequest> decode_render_request(std::string_view payload);
api::Expected<Reply> decode_reply(std::string_view payload);

}  // namespace swatchd::server::wire
