#include "server/request_id.hpp"

#include <algorithm>
#include <cstdint>
#include <random>

namespace swatchd::server {

bool is_sane_request_id(std::string_view id) {
  if (id.empty() || id.size() > kMaxRequestIdLength) return false;
  return std::all_of(id.begin(), id.end(), [](char c) {
    const bool alnum = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
    return alnum || std::string_view("._:+=/@-").find(c) != std::string_view::npos;
  });
}

std::string new_request_id() {
  // One generator per thread, seeded from the OS: ids need to be unique, not secret.
  thread_local std::mt19937_64 rng([] {
    std::random_device rd;
    std::seed_seq seq{rd(), rd(), rd(), rd(), rd(), rd(), rd(), rd()};
    return std::mt19937_64(seq);
  }());
  static constexpr char kHex[] = "0123456789abcdef";
  std::string id(32, '0');
  for (int half = 0; half < 2; ++half) {
    std::uint64_t bits = rng();
    for (int i = 0; i < 16; ++i, bits >>= 4) id[half * 16 + i] = kHex[bits & 15];
  }
  return id;
}

std::string request_id_for(const httplib::Request& req) {
  if (req.get_header_value_count(kRequestIdHeader) == 1) {
    std::string id = req.get_header_value(kRequestIdHeader);
    if (is_sane_request_id(id)) return id;
  }
  return new_request_id();
}

}  // namespace swatchd::server
