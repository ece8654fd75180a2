// Helpers for the /metrics, request-id and access-log tests: a scrape parsed into series, a
// sink that collects access-log lines, and a wait for what is counted after an answer is written.
#pragma once

#include <chrono>
#include <cstdlib>
#include <functional>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <httplib.h>

namespace swatchd::testkit {

// "name{labels}" -> value, for every sample line of a Prometheus text-format scrape.
using Series = std::map<std::string, double>;

inline Series parse_scrape(const std::string& text) {
  Series out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto space = line.rfind(' ');
    if (space == std::string::npos) continue;
    out[line.substr(0, space)] = std::strtod(line.c_str() + space + 1, nullptr);
  }
  return out;
}

inline double at(const Series& s, const std::string& key) {
  const auto it = s.find(key);
  return it == s.end() ? 0.0 : it->second;
}

// A scrape of GET /metrics; empty when it fails.
inline Series scrape(httplib::Client& client) {
  auto res = client.Get("/metrics");
  if (!res || res->status != 200) return {};
  return parse_scrape(res->body);
}

// Requests are counted once their answer is written, so a client may see the answer first:
// polls `ok` for up to two seconds.
inline bool eventually(const std::function<bool()>& ok) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (!ok()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

class LineSink {
 public:
  std::function<void(const std::string&)> sink() {
    return [this](const std::string& line) {
      std::lock_guard lock(mutex_);
      lines_.push_back(line);
    };
  }
  std::vector<std::string> lines() const {
    std::lock_guard lock(mutex_);
    return lines_;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<std::string> lines_;
};

}  // namespace swatchd::testkit
