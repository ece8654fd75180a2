#include "server/auth.hpp"

#include <openssl/crypto.h>
#include <openssl/evp.h>

#include <fstream>
#include <iterator>
#include <sstream>

#include "server/static_page.hpp"

namespace swatchd::server {
namespace {

std::string digest(const std::string& token) {
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int n = 0;
  EVP_Digest(token.data(), token.size(), md, &n, EVP_sha256(), nullptr);
  return std::string(reinterpret_cast<const char*>(md), n);
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

api::Expected<std::vector<std::string>> read_digests(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    return api::make_error(api::ErrorCode::Internal,
                           "the auth tokens file " + path + " cannot be read");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::string> out;
  for (const auto& t : parse_tokens(text)) out.push_back(digest(t));
  if (out.empty())
    return api::make_error(api::ErrorCode::Internal,
                           "the auth tokens file " + path + " holds no token");
  return out;
}

AuthFailure unauthorized(const char* detail, bool wrong) {
  return {problem_from_error(api::make_error(api::ErrorCode::Unauthorized, detail)),
          wrong ? R"(Bearer realm="swatchd", error="invalid_token")" : R"(Bearer realm="swatchd")"};
}

}  // namespace

std::vector<std::string> parse_tokens(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    const std::string t = trim(line);
    if (!t.empty() && t[0] != '#') out.push_back(t);
  }
  return out;
}

api::Expected<std::unique_ptr<Auth>> Auth::create(AuthConfig config) {
  std::unique_ptr<Auth> auth(new Auth(std::move(config)));
  auto n = auth->reload();
  if (!n) return n.error();
  return auth;
}

api::Expected<std::size_t> Auth::reload() {
  auto digests = read_digests(config_.tokens_file);
  if (!digests) return digests.error();
  std::lock_guard lock(mutex_);
  digests_ = std::move(*digests);
  return digests_.size();
}

std::size_t Auth::token_count() const {
  std::lock_guard lock(mutex_);
  return digests_.size();
}

bool Auth::is_open(const std::string& path) const {
  if (path == "/healthz" || path == "/readyz") return true;
  if (path == "/metrics") return !config_.protect_metrics;
  return find_static_file(path) != nullptr;  // the upload page: static files, no data
}

std::optional<AuthFailure> Auth::check(const httplib::Request& req) const {
  if (is_open(req.path)) return std::nullopt;
  const std::string header = req.get_header_value("Authorization");
  constexpr std::string_view kScheme = "bearer ";
  if (header.size() <= kScheme.size() ||
      !std::equal(kScheme.begin(), kScheme.end(), header.begin(),
                  [](char a, char b) { return a == std::tolower(static_cast<unsigned char>(b)); }))
    return unauthorized("this route needs an Authorization: Bearer <token> header", false);
  const std::string presented = digest(trim(header.substr(kScheme.size())));
  bool match = false;
  {
    std::lock_guard lock(mutex_);
    for (const auto& d : digests_)  // every token, whatever matched: the time says nothing
      match |=
          d.size() == presented.size() && CRYPTO_memcmp(d.data(), presented.data(), d.size()) == 0;
  }
  if (match) return std::nullopt;
  return unauthorized("the bearer token is not one of the service's tokens", true);
}

}  // namespace swatchd::server
