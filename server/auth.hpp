// Bearer tokens: --auth-tokens-file / SWATCHD_AUTH_TOKENS_FILE holds one token per line (blank
// lines and lines starting with '#' are skipped), several at once so they can be rotated; the
// file is re-read on SIGHUP (reload()). A request must carry `Authorization: Bearer <token>`;
// a missing or wrong one is 401 problem+json with WWW-Authenticate. /healthz, /readyz and the
// upload page's static files stay open; /metrics too unless closed. Tokens are kept as SHA-256
// digests and compared in constant time (CRYPTO_memcmp, every token, no early exit). Without a
// file nothing is checked.
#pragma once

#include <httplib.h>

#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "api/error.hpp"
#include "server/problem.hpp"

namespace swatchd::server {

struct AuthConfig {
  std::string tokens_file;       // empty: no authentication
  bool protect_metrics = false;  // --auth-metrics: /metrics needs a token too
};

struct AuthFailure {
  Problem problem;        // 401 unauthorized
  std::string challenge;  // the WWW-Authenticate value (RFC 6750 3)
};

class Auth {
 public:
  // Reads the file; an error when it cannot be read or holds no token.
  static api::Expected<std::unique_ptr<Auth>> create(AuthConfig config);

  // Re-reads the file; on an error the tokens in force stay and the error is returned.
  api::Expected<std::size_t> reload();  // the number of tokens now in force

  // nullopt: let the request through; otherwise the 401 to answer.
  std::optional<AuthFailure> check(const httplib::Request& req) const;

  std::size_t token_count() const;

 private:
  explicit Auth(AuthConfig config) : config_(std::move(config)) {}
  bool is_open(const std::string& path) const;

  AuthConfig config_;
  mutable std::mutex mutex_;
  std::vector<std::string> digests_;  // SHA-256 of each token, raw bytes
};

// The tokens of a file's text: one a line, trimmed, blank and '#' lines skipped.
std::vector<std::string> parse_tokens(const std::string& text);

}  // namespace swatchd::server
