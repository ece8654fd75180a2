// `swatchd health`: one GET with cpp-httplib's client, exit 0/1.
#include "server/cli_health.hpp"

#include <httplib.h>

#include <charconv>
#include <cstdlib>
#include <iostream>
#include <optional>
#include <string_view>

namespace swatchd::server {
namespace {

const char* kHealthHelp =
    "usage: swatchd health [--host H] [--port P]\n"
    "Exits 0 when GET /readyz on the service answers 200 within 1 s, else 1.\n"
    "  --host H  (SWATCHD_HOST, default 127.0.0.1; 0.0.0.0 and :: probe loopback)\n"
    "  --port P  (SWATCHD_PORT, default 8080)\n";

std::optional<int> parse_port(std::string_view s) {
  int v = 0;
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size() || v < 1 || v > 65535)
    return std::nullopt;
  return v;
}

std::string probe_host(const std::string& listen_host) {
  if (listen_host.empty() || listen_host == "0.0.0.0") return "127.0.0.1";
  if (listen_host == "::" || listen_host == "[::]") return "::1";
  return listen_host;
}

bool set_port(HealthTarget& t, std::string_view value, const char* name) {
  const auto port = parse_port(value);
  if (!port) {
    std::cerr << "swatchd health: " << name << "=" << value << " is not a port (1..65535)\n";
    return false;
  }
  t.port = *port;
  return true;
}

}  // namespace

int probe_health(const HealthTarget& target, std::string& why) {
  httplib::Client client(probe_host(target.host), target.port);
  const auto sec = std::chrono::duration_cast<std::chrono::seconds>(target.timeout);
  const auto usec = std::chrono::duration_cast<std::chrono::microseconds>(target.timeout - sec);
  client.set_connection_timeout(sec.count(), usec.count());
  client.set_read_timeout(sec.count(), usec.count());
  client.set_write_timeout(sec.count(), usec.count());
  const auto res = client.Get(target.path);
  if (!res) {
    why = "no answer from " + probe_host(target.host) + ":" + std::to_string(target.port) + ": " +
          httplib::to_string(res.error()) + " error";
    return 1;
  }
  why = "GET " + target.path + " answered " + std::to_string(res->status);
  return res->status == 200 ? 0 : 1;
}

int run_health(int argc, char** argv) {
  HealthTarget target;
  if (const char* h = std::getenv("SWATCHD_HOST")) target.host = h;
  if (const char* p = std::getenv("SWATCHD_PORT"))
    if (!set_port(target, p, "SWATCHD_PORT")) return 1;
  for (int i = 2; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (a == "--help" || a == "-h") {
      std::cout << kHealthHelp;
      return 0;
    }
    if ((a == "--host" || a == "--port") && i + 1 < argc) {
      const char* value = argv[++i];
      if (a == "--host")
        target.host = value;
      else if (!set_port(target, value, "--port"))
        return 1;
      continue;
    }
    std::cerr << "swatchd health: unknown or incomplete option " << a << "\n" << kHealthHelp;
    return 1;
  }
  std::string why;
  const int code = probe_health(target, why);
  (code == 0 ? std::cout : std::cerr) << "swatchd health: " << why << "\n";
  return code;
}

}  // namespace swatchd::server
