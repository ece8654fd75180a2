// The limits a container runtime gives this process (its CPU quota and memory limit), and what
// `swatchd serve` sizes from them. The CPU quota (cgroup v2 cpu.max, else cgroup v1 CFS files)
// sets the CPUs the workers plan for (so lavapipe's thread count), the HTTP threads and the
// render queue; the memory limit (cgroup v2 memory.max, else v1 memory.limit_in_bytes) caps each
// render worker's share. Parsing is pure; the cgroup root is a parameter so tests can point it at
// a folder of their own.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace swatchd::server {

struct CpuQuota {
  std::optional<double> cpus;  // quota / period (1.5 = one and a half CPUs); empty = no limit
  std::string source;          // the file read, "" when there was none
  std::string error;           // the file was there but did not parse (then cpus is empty)
};

// cgroup v2 cpu.max: "max 100000" (no limit) or "<quota> <period>" in microseconds.
CpuQuota parse_cpu_max(std::string_view text);
// cgroup v1: cpu.cfs_quota_us ("-1" = no limit) and cpu.cfs_period_us.
CpuQuota parse_cfs_quota(std::string_view quota_us, std::string_view period_us);
// <root>/cpu.max, else <root>/cpu/ or <root>/cpu,cpuacct/cpu.cfs_{quota,period}_us.
CpuQuota read_cpu_quota(const std::filesystem::path& cgroup_root = "/sys/fs/cgroup");

struct CpuSizing {
  int cpus = 1;            // whole CPUs to plan for: floor(quota) in [1, online], else online
  int max_concurrent = 1;  // renders admitted at once
  int max_queued = 8;      // renders waiting for a slot
};
// online: the CPUs this process may run on (sched_getaffinity), >= 1.
CpuSizing size_for_cpus(const CpuQuota& quota, int online);

struct MemoryLimit {
  std::optional<std::uint64_t> bytes;  // empty = no limit
  std::string source;                  // the file read, "" when there was none
  std::string error;                   // the file was there but did not parse
};
// cgroup v2 memory.max: "max" or bytes.
MemoryLimit parse_memory_max(std::string_view text);
// <root>/memory.max, else <root>/memory/memory.limit_in_bytes (a value near 2^63 = no limit).
MemoryLimit read_memory_limit(const std::filesystem::path& cgroup_root = "/sys/fs/cgroup");

// The resident MiB each of `workers` render workers may use under a container memory limit:
// what the HTTP process keeps (a quarter of the limit, at most 512 MiB) off the top, the rest
// split evenly, never under 128 MiB. Empty without a limit.
std::optional<std::uint64_t> worker_memory_share_mb(const MemoryLimit& limit, int workers);

// `swatchd serve` start-up, before the workers exist: reads the quota; when there is one, sets
// the default renders at once / queued (flags parsed afterwards still override them); logs the
// choice on stderr. Returns the CPUs to plan for, from which server/render_stack sizes the
// workers and each worker's LP_NUM_THREADS.
struct HttpConfig;
int apply_cpu_quota(HttpConfig& http);
// Reads the memory limit and logs it; the workers' share is taken when their number is known
// (server/render_stack), so that --workers counts.
MemoryLimit apply_memory_limit();

}  // namespace swatchd::server
