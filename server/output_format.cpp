#include "server/output_format.hpp"

#include <array>
#include <string>

namespace swatchd::server {
namespace {

struct Candidate {
  api::Format format;
  std::string_view type, subtype;
};

// Server preference, used only between types the client likes equally.
constexpr std::array<Candidate, 4> kCandidates = {{{api::Format::Png, "image", "png"},
                                                   {api::Format::Webp, "image", "webp"},
                                                   {api::Format::Avif, "image", "avif"},
                                                   {api::Format::Jpeg, "image", "jpeg"}}};

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto lower = [](char c) { return c >= 'A' && c <= 'Z' ? char(c - 'A' + 'a') : c; };
    if (lower(a[i]) != lower(b[i])) return false;
  }
  return true;
}

// A qvalue (RFC 9110, 12.4.2: 0 to 1, at most three decimals) in thousandths; -1 if malformed.
int parse_q(std::string_view v) {
  v = trim(v);
  if (v.empty() || (v[0] != '0' && v[0] != '1')) return -1;
  int whole = v[0] - '0', frac = 0, digits = 0;
  if (v.size() > 1) {
    if (v[1] != '.' || v.size() > 5) return -1;
    for (char c : v.substr(2)) {
      if (c < '0' || c > '9') return -1;
      frac = frac * 10 + (c - '0');
      ++digits;
    }
  }
  for (; digits < 3; ++digits) frac *= 10;
  const int q = whole * 1000 + frac;
  return q > 1000 ? -1 : q;
}

// How well one media range matches a candidate: 0 none, 1 */*, 2 type/*, 3 type/subtype.
int specificity(std::string_view range, const Candidate& c) {
  const std::size_t slash = range.find('/');
  if (slash == std::string_view::npos) return 0;
  const std::string_view type = trim(range.substr(0, slash)), sub = trim(range.substr(slash + 1));
  if (type == "*" && sub == "*") return 1;
  if (!iequals(type, c.type)) return 0;
  if (sub == "*") return 2;
  return iequals(sub, c.subtype) ? 3 : 0;
}

struct Preference {
  int q = -1;  // thousandths; -1 = the header does not mention it
  int specificity = 0;
};

// The q the header gives `c`: that of the most specific range matching it (RFC 9110, 12.5.1).
Preference preference(std::string_view accept, const Candidate& c) {
  Preference best;
  while (!accept.empty()) {
    const std::size_t comma = accept.find(',');
    std::string_view item = accept.substr(0, comma);
    accept = comma == std::string_view::npos ? std::string_view() : accept.substr(comma + 1);
    const std::size_t semi = item.find(';');
    const int s = specificity(item.substr(0, semi), c);
    if (s == 0 || s < best.specificity) continue;
    int q = 1000;
    for (std::string_view params = semi == std::string_view::npos ? "" : item.substr(semi + 1);
         !params.empty();) {
      const std::size_t next = params.find(';');
      const std::string_view p = trim(params.substr(0, next));
      params = next == std::string_view::npos ? std::string_view() : params.substr(next + 1);
      if (p.size() >= 2 && (p[0] == 'q' || p[0] == 'Q') && p[1] == '=') q = parse_q(p.substr(2));
    }
    if (q < 0) continue;  // a malformed qvalue: the range is ignored
    if (s > best.specificity || q > best.q) best = {q, s};
  }
  return best;
}

}  // namespace

const char* media_type(api::Format format) {
  switch (format) {
    case api::Format::Exr:
      return "image/x-exr";
    case api::Format::Webp:
      return "image/webp";
    case api::Format::Jpeg:
      return "image/jpeg";
    case api::Format::Avif:
      return "image/avif";
    case api::Format::Png:
    case api::Format::Auto:
      break;
  }
  return "image/png";
}

const char* file_extension(api::Format format) {
  switch (format) {
    case api::Format::Exr:
      return ".exr";
    case api::Format::Webp:
      return ".webp";
    case api::Format::Jpeg:
      return ".jpg";
    case api::Format::Avif:
      return ".avif";
    case api::Format::Png:
    case api::Format::Auto:
      break;
  }
  return ".png";
}

api::Format negotiate_format(std::string_view accept, bool transparent) {
  api::Format chosen = api::Format::Png;
  Preference chosen_pref;
  for (const Candidate& c : kCandidates) {
    if (transparent && c.format == api::Format::Jpeg) continue;
    const Preference p = preference(accept, c);
    if (p.q <= 0) continue;
    const bool explicit_beats = p.specificity == 3 && chosen_pref.specificity < 3;
    if (p.q > chosen_pref.q || (p.q == chosen_pref.q && explicit_beats)) {
      chosen = c.format;
      chosen_pref = p;
    }
  }
  return chosen;
}

bool resolve_auto_format(api::Params& params, std::string_view accept) {
  bool transparent = false;
  for (const auto& [name, value] : params)
    if (name == "background" && value == "transparent") transparent = true;
  bool resolved = false;
  for (auto& [name, value] : params) {
    if (name != "format" || value != "auto") continue;
    value = api::to_string(negotiate_format(accept, transparent));
    resolved = true;
  }
  return resolved;
}

}  // namespace swatchd::server
