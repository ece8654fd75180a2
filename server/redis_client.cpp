#include "server/redis_client.hpp"

#include <hiredis/hiredis.h>
#include <sys/time.h>

#include <charconv>

namespace swatchd::server {
namespace {

timeval to_timeval(std::chrono::milliseconds ms) {
  return timeval{static_cast<time_t>(ms.count() / 1000),
                 static_cast<suseconds_t>((ms.count() % 1000) * 1000)};
}

RedisReply copy(const redisReply* r) {
  RedisReply out;
  switch (r->type) {
    case REDIS_REPLY_STRING:
    case REDIS_REPLY_STATUS:
      out.type = RedisReply::Type::String;
      out.str.assign(r->str, r->len);
      break;
    case REDIS_REPLY_ERROR:
      out.type = RedisReply::Type::Error;
      out.str.assign(r->str, r->len);
      break;
    case REDIS_REPLY_INTEGER:
      out.type = RedisReply::Type::Integer;
      out.integer = r->integer;
      break;
    case REDIS_REPLY_ARRAY:
      out.type = RedisReply::Type::Array;
      for (std::size_t i = 0; i < r->elements; ++i) out.elements.push_back(copy(r->element[i]));
      break;
    default:
      out.type = RedisReply::Type::Nil;
  }
  return out;
}

RedisReply failure(std::string why) {
  RedisReply r;
  r.type = RedisReply::Type::Error;
  r.str = std::move(why);
  return r;
}

bool whole_number(std::string_view s, int& out, int max) {
  int v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size() || v < 0 || v > max) return false;
  out = v;
  return true;
}

}  // namespace

api::Expected<RedisAddress> parse_redis_url(const std::string& url) {
  const auto bad = [&](const std::string& rule) {
    return api::make_error(
        api::ErrorCode::InvalidOption,
        "SWATCHD_REDIS_URL '" + url + "': " + rule + " (the form is redis://host[:port][/db])");
  };
  constexpr std::string_view kScheme = "redis://";
  std::string_view rest = url;
  if (rest.substr(0, kScheme.size()) != kScheme) return bad("the scheme must be redis://");
  rest.remove_prefix(kScheme.size());
  RedisAddress a;
  const std::size_t slash = rest.find('/');
  if (slash != std::string_view::npos) {
    if (!whole_number(rest.substr(slash + 1), a.db, 15)) return bad("the db must be 0..15");
    rest = rest.substr(0, slash);
  }
  if (rest.find('@') != std::string_view::npos) return bad("credentials are not supported");
  const std::size_t colon = rest.rfind(':');
  if (colon != std::string_view::npos) {
    if (!whole_number(rest.substr(colon + 1), a.port, 65535) || a.port == 0)
      return bad("the port must be 1..65535");
    rest = rest.substr(0, colon);
  }
  if (rest.empty()) return bad("the host is empty");
  a.host = std::string(rest);
  return a;
}

RedisClient::RedisClient(RedisAddress address, std::chrono::milliseconds timeout)
    : address_(std::move(address)), timeout_(timeout) {}

RedisClient::~RedisClient() {
  if (ctx_ != nullptr) redisFree(ctx_);
}

bool RedisClient::connect(std::string& why) {
  if (ctx_ != nullptr && ctx_->err == 0) return true;
  if (ctx_ != nullptr) redisFree(ctx_);
  ctx_ = redisConnectWithTimeout(address_.host.c_str(), address_.port, to_timeval(timeout_));
  if (ctx_ == nullptr || ctx_->err != 0) {
    why = "cannot reach Redis at " + address_.host + ":" + std::to_string(address_.port) + ": " +
          (ctx_ != nullptr ? ctx_->errstr : "out of memory");
    return false;
  }
  redisSetTimeout(ctx_, to_timeval(timeout_));
  if (address_.db != 0) {
    auto* r = static_cast<redisReply*>(redisCommand(ctx_, "SELECT %d", address_.db));
    const bool ok = r != nullptr && r->type != REDIS_REPLY_ERROR;
    if (r != nullptr) freeReplyObject(r);
    if (!ok) {
      why = "Redis refused SELECT " + std::to_string(address_.db);
      return false;
    }
  }
  return true;
}

RedisReply RedisClient::command(const std::vector<std::string>& args,
                                std::optional<std::chrono::milliseconds> block) {
  std::string why;
  if (!connect(why)) return failure(why);
  std::vector<const char*> argv;
  std::vector<std::size_t> lengths;
  for (const auto& a : args) {
    argv.push_back(a.data());
    lengths.push_back(a.size());
  }
  if (block) redisSetTimeout(ctx_, to_timeval(*block + timeout_));
  auto* r = static_cast<redisReply*>(
      redisCommandArgv(ctx_, static_cast<int>(argv.size()), argv.data(), lengths.data()));
  if (block && ctx_->err == 0) redisSetTimeout(ctx_, to_timeval(timeout_));
  if (r == nullptr) return failure(std::string("Redis: ") + ctx_->errstr);  // ctx_->err is set
  RedisReply out = copy(r);
  freeReplyObject(r);
  return out;
}

}  // namespace swatchd::server
