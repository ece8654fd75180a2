#include "server/etag.hpp"

namespace swatchd::server {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

}  // namespace

bool if_none_match_matches(std::string_view header, std::string_view etag) {
  const std::string_view opaque = etag.rfind("W/", 0) == 0 ? etag.substr(2) : etag;
  while (!header.empty()) {
    const std::size_t comma = header.find(',');
    std::string_view tag = trim(header.substr(0, comma));
    header = comma == std::string_view::npos ? std::string_view() : header.substr(comma + 1);
    if (tag == "*") return true;
    if (tag.rfind("W/", 0) == 0) tag.remove_prefix(2);
    if (!tag.empty() && tag == opaque) return true;
  }
  return false;
}

}  // namespace swatchd::server
