// One connection to Redis through hiredis (Debian's libhiredis), synchronous, for one thread at a
// time: `SWATCHD_REDIS_URL` parsed, commands sent as binary-safe argument vectors (no format
// strings), replies copied out. A broken connection is reopened on the next command.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "api/error.hpp"

struct redisContext;

namespace swatchd::server {

// redis://host[:port][/db] (port 6379, db 0 by default). nullopt-like error naming the rule.
struct RedisAddress {
  std::string host;
  int port = 6379;
  int db = 0;
};
api::Expected<RedisAddress> parse_redis_url(const std::string& url);

// What a command answered: a status or bulk string, an integer, nil, an array, or an error.
struct RedisReply {
  enum class Type { String, Integer, Nil, Array, Error } type = Type::Nil;
  std::string str;  // String, Error
  long long integer = 0;
  std::vector<RedisReply> elements;  // Array
  bool ok() const { return type != Type::Error; }
};

class RedisClient {
 public:
  explicit RedisClient(RedisAddress address,
                       std::chrono::milliseconds timeout = std::chrono::seconds(5));
  ~RedisClient();
  RedisClient(const RedisClient&) = delete;
  RedisClient& operator=(const RedisClient&) = delete;

  // Sends one command. Error (type Error, str = why) when the connection fails or Redis refuses.
  // `block` > timeout for a blocking command (BRPOP): the socket waits that long.
  RedisReply command(const std::vector<std::string>& args,
                     std::optional<std::chrono::milliseconds> block = std::nullopt);

 private:
  bool connect(std::string& why);
  RedisAddress address_;
  std::chrono::milliseconds timeout_;
  redisContext* ctx_ = nullptr;
};

}  // namespace swatchd::server
