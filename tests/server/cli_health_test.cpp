// `swatchd health` against a real loopback server (ready, then not ready) and a closed port, in
// process and through the built binary (the CLI dispatcher's wiring and its exit codes).
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

#include "http_harness.hpp"
#include "server/cli_health.hpp"
#include "tests/support/build_paths.hpp"

namespace {

using namespace swatchd;
using namespace std::chrono_literals;

// A port bound on loopback but never listened on: a connect there is refused at once.
class ClosedPort {
 public:
  ClosedPort() {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof a;
    if (fd_ < 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
        ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len) != 0)
      throw std::runtime_error("cannot bind a loopback port");
    port_ = ntohs(a.sin_port);
  }
  ~ClosedPort() { ::close(fd_); }
  int port() const { return port_; }

 private:
  int fd_ = -1, port_ = 0;
};

server::HealthTarget target(int port) {
  server::HealthTarget t;
  t.port = port;
  return t;
}

TEST(HealthProbe, ReadyServerIsHealthy) {
  testkit::RunningServer s;
  std::string why;
  EXPECT_EQ(server::probe_health(target(s.port()), why), 0) << why;
  EXPECT_EQ(why, "GET /readyz answered 200");
}

TEST(HealthProbe, NotReadyServerIsUnhealthy) {
  testkit::RunningServer s;
  s.http().set_ready(false);
  std::string why;
  EXPECT_EQ(server::probe_health(target(s.port()), why), 1);
  EXPECT_EQ(why, "GET /readyz answered 503");
}

TEST(HealthProbe, ClosedPortIsUnhealthyWithinTheTimeout) {
  ClosedPort closed;
  std::string why;
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(server::probe_health(target(closed.port()), why), 1);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 1500ms);
  EXPECT_NE(why.find("no answer from 127.0.0.1:" + std::to_string(closed.port())),
            std::string::npos)
      << why;
}

TEST(HealthProbe, WildcardListenAddressProbesLoopback) {
  testkit::RunningServer s;
  server::HealthTarget t = target(s.port());
  t.host = "0.0.0.0";
  std::string why;
  EXPECT_EQ(server::probe_health(t, why), 0) << why;
}

// Runs the built binary with arguments and returns its exit code (-1 if it did not exit).
int run_binary(const std::vector<std::string>& args) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<char*> argv;
    std::string bin = swatchd::test::swatchd_binary();
    argv.push_back(bin.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::unsetenv("SWATCHD_PORT");
    ::unsetenv("SWATCHD_HOST");
    ::execv(bin.c_str(), argv.data());
    ::_exit(127);
  }
  int status = 0;
  if (pid < 0 || ::waitpid(pid, &status, 0) != pid || !WIFEXITED(status)) return -1;
  return WEXITSTATUS(status);
}

TEST(HealthCommand, ExitsZeroAgainstAReadyServerAndOneAgainstAClosedPort) {
  testkit::RunningServer s;
  EXPECT_EQ(run_binary({"health", "--port", std::to_string(s.port())}), 0);
  ClosedPort closed;
  EXPECT_EQ(run_binary({"health", "--port", std::to_string(closed.port())}), 1);
}

TEST(HealthCommand, BadPortIsRefusedWithExitOne) {
  EXPECT_EQ(run_binary({"health", "--port", "70000"}), 1);
  EXPECT_EQ(run_binary({"health", "--port", "8080x"}), 1);
  EXPECT_EQ(run_binary({"health", "--bogus"}), 1);
}

}  // namespace
