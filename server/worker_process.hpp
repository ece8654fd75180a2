// The process side of a render worker: start one with a socket to it, read its resident
// memory, end it. Linux only (posix_spawn, /proc).
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "api/error.hpp"

namespace swatchd::server {

struct WorkerProcess {
  pid_t pid = -1;
  int fd = -1;  // our end of the socketpair (close-on-exec); the worker has its end as --fd 3
};

// posix_spawn of `command` + {"--fd", "3"} with the socket's other end as descriptor 3, the
// default signal mask and dispositions, in its own process group (a terminal's Ctrl-C reaches
// the server, which stops gracefully, not the workers), and `environment` set on top of ours.
api::Expected<WorkerProcess> spawn_worker(
    const std::vector<std::string>& command,
    const std::vector<std::pair<std::string, std::string>>& environment);

// Resident set size from /proc/<pid>/statm; 0 if it cannot be read.
std::uint64_t resident_bytes(pid_t pid);

// SIGKILL, then waitpid. Returns how the process ended ("killed by signal 9 (Killed)",
// "exited with status 3"), for error details.
std::string kill_and_reap(pid_t pid);

// How a waitpid status reads ("killed by signal 11 (Segmentation fault)").
std::string describe_exit(int status);

}  // namespace swatchd::server
