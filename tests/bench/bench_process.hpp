// Benchmark helpers (not a test): a `swatchd serve` child process on a loopback port, timed from
// exec to its first /readyz 200, and the Server-Timing header parsed. bench_swatches.cpp runs
// two of them side by side (this build and a baseline) so both see the same machine load.
#pragma once

#include <arpa/inet.h>
#include <httplib.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace bench {

using Clock = std::chrono::steady_clock;

inline double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

inline double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, std::size_t(p * double(v.size() - 1) + 0.5));
  return v[i];
}
inline double median(std::vector<double> v) {
  return percentile(std::move(v), 0.5);
}

// Server-Timing "parse;dur=1.00, render;dur=2.00, ..." -> {parse: 1, render: 2, ...}
inline std::map<std::string, double> parse_server_timing(const std::string& h) {
  std::map<std::string, double> out;
  std::size_t pos = 0;
  while (pos < h.size()) {
    const auto end = h.find(',', pos);
    const std::string item =
        h.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
    const auto semi = item.find(";dur=");
    if (semi != std::string::npos) {
      std::string name = item.substr(0, semi);
      name.erase(0, name.find_first_not_of(' '));
      out[name] = std::atof(item.c_str() + semi + 5);
    }
    if (end == std::string::npos) break;
    pos = end + 1;
  }
  return out;
}

// A free loopback port (bound, read and released: another process could take it in between,
// which a benchmark may accept).
inline int free_port() {
  // A plain socket, closed before the server binds. (httplib::Server::bind_to_any_port listens,
  // and stop() leaves that socket open when no loop served it: with SO_REUSEPORT it then took a
  // share of the server's connections, which nobody answered, and a /readyz poll hung.)
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  int port = 0;
  if (fd >= 0 && ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0)
    port = ntohs(a.sin_port);
  if (fd >= 0) ::close(fd);
  return port;
}

// `binary serve` on a free port, with `env` added to the environment.
class ServerProcess {
 public:
  // The result cache is off (--result-cache-bytes 0): a repeated request must render, not hit.
  ServerProcess(const std::string& binary, const std::vector<std::string>& env) {
    port_ = free_port();
    const auto t0 = Clock::now();
    pid_ = fork();
    if (pid_ == 0) {
      for (const std::string& e : env) putenv(const_cast<char*>(e.c_str()));
      const std::string port = std::to_string(port_);
      execl(binary.c_str(), binary.c_str(), "serve", "--host", "127.0.0.1", "--port", port.c_str(),
            "--result-cache-bytes", "0", static_cast<char*>(nullptr));
      std::perror("exec");
      _exit(127);
    }
    client_ = std::make_unique<httplib::Client>("127.0.0.1", port_);
    client_->set_connection_timeout(0, 50000);
    client_->set_read_timeout(600, 0);
    for (int i = 0; i < 6000; ++i) {  // up to 60 s
      auto res = client_->Get("/readyz");
      if (res && res->status == 200) {
        ready_ms_ = ms_since(t0);
        break;
      }
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  ~ServerProcess() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      int status = 0;
      waitpid(pid_, &status, 0);
    }
  }
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  bool ready() const { return ready_ms_ > 0; }
  double ready_ms() const { return ready_ms_; }  // exec to the first /readyz 200
  httplib::Client& client() { return *client_; }
  int port() const { return port_; }

 private:
  pid_t pid_ = -1;
  int port_ = 0;
  double ready_ms_ = 0;
  std::unique_ptr<httplib::Client> client_;
};

}  // namespace bench
