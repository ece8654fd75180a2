// `swatchd health`: a probe for container health checks that needs no shell tools. It sends
// GET /readyz to the address `swatchd serve` is configured for (SWATCHD_HOST / SWATCHD_PORT, or
// --host / --port) with a 1 s timeout, and exits 0 on 200, else 1 with the reason on stderr.
#pragma once

#include <chrono>
#include <string>

namespace swatchd::server {

struct HealthTarget {
  std::string host = "127.0.0.1";  // a wildcard listen address (0.0.0.0, ::) probes loopback
  int port = 8080;
  std::string path = "/readyz";
  std::chrono::milliseconds timeout{1000};
};

// 0 when GET target.path answers 200; else 1, with `why` saying what happened.
int probe_health(const HealthTarget& target, std::string& why);

// The subcommand: argv[1] is "health". Exit 0 healthy, 1 unhealthy or misconfigured (a health
// check reads 2 as reserved), 0 for --help.
int run_health(int argc, char** argv);

}  // namespace swatchd::server
