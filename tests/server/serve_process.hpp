// `swatchd serve` as a user runs it, for tests: the built binary spawned with flags and extra
// environment variables on an ephemeral port (read from its "listening on" line on stderr),
// signalled and reaped by the test. The destructor sends SIGKILL if the test has not reaped it.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <httplib.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "tests/support/build_paths.hpp"

extern char** environ;

namespace swatchd::testkit {

class ServeProcess {
 public:
  ServeProcess(std::vector<std::string> flags,
               std::vector<std::pair<std::string, std::string>> env = {}) {
    char path[] = "/tmp/swatchd-serve-XXXXXX";
    const int fd = ::mkstemp(path);
    if (fd >= 0) ::close(fd);
    log_ = path;
    std::vector<std::string> args = {swatchd::test::swatchd_binary(), "serve", "--port", "0"};
    args.insert(args.end(), flags.begin(), flags.end());
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::vector<std::string> envs;
    for (char** e = environ; *e; ++e) envs.emplace_back(*e);
    for (const auto& [k, v] : env) envs.push_back(k + "=" + v);
    std::vector<char*> envp;
    for (auto& e : envs) envp.push_back(e.data());
    envp.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 2, log_.c_str(), O_WRONLY | O_TRUNC, 0600);
    if (::posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), envp.data()) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  ~ServeProcess() {
    if (pid_ > 0 && !reaped_) {
      ::kill(pid_, SIGKILL);
      int st = 0;
      ::waitpid(pid_, &st, 0);
    }
    ::unlink(log_.c_str());
  }
  ServeProcess(const ServeProcess&) = delete;
  ServeProcess& operator=(const ServeProcess&) = delete;

  pid_t pid() const { return pid_; }
  std::string log() const {
    std::ifstream in(log_);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

  // The port from the "listening on http://host:port" line; 0 when it did not come in time.
  int wait_for_port(std::chrono::seconds timeout = std::chrono::seconds(30)) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end && !exited()) {
      const std::string text = log();
      const auto at = text.find("listening on http://");
      if (at != std::string::npos) {
        const auto colon = text.find(':', at + 20);
        if (colon != std::string::npos) return port_ = std::atoi(text.c_str() + colon + 1);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return 0;
  }
  int port() const { return port_; }

  std::unique_ptr<httplib::Client> client(int read_timeout_s = 120) const {
    auto c = std::make_unique<httplib::Client>("127.0.0.1", port_);
    c->set_read_timeout(read_timeout_s, 0);
    c->set_connection_timeout(5, 0);
    return c;
  }

  // True once /readyz answers 200 (a worker holds a device).
  bool wait_ready(std::chrono::seconds timeout = std::chrono::seconds(180)) const {
    auto c = client(5);
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end && !exited()) {
      auto r = c->Get("/readyz");
      if (r && r->status == 200) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }

  // True once `n` workers have said "render worker <pid> ready" on stderr.
  bool wait_workers(int n, std::chrono::seconds timeout = std::chrono::seconds(180)) const {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end && !exited()) {
      const std::string text = log();
      int seen = 0;
      for (auto at = text.find("render worker "); at != std::string::npos;
           at = text.find("render worker ", at + 1))
        seen += text.compare(text.find(' ', at + 14), 7, " ready\n") == 0;
      if (seen >= n) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }

  bool exited() const {
    if (reaped_) return true;
    int st = 0;
    const pid_t r = ::waitpid(pid_, &st, WNOHANG);
    if (r == pid_) {
      reaped_ = true;
      status_ = st;
    }
    return reaped_;
  }
  // The exit status (waitpid's) once it ended within `timeout`; -1 when it is still running.
  int wait_exit(std::chrono::milliseconds timeout) const {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (!exited() && std::chrono::steady_clock::now() < end)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return reaped_ ? status_ : -1;
  }

 private:
  pid_t pid_ = -1;
  int port_ = 0;
  std::string log_;
  mutable bool reaped_ = false;
  mutable int status_ = 0;
};

// One material, plain red: the smallest valid upload.
inline const std::string kRedGltf =
    R"({"asset":{"version":"2.0"},"materials":[{"name":"red","pbrMetallicRoughness":)"
    R"({"baseColorFactor":[1,0,0,1],"metallicFactor":0}}]})";

}  // namespace swatchd::testkit
