// The CPU quota a container runtime gives this process (cgroup v2 cpu.max, else cgroup v1 CFS
// files), and what `swatchd serve` sizes from it: the CPUs the workers plan for (so lavapipe's
// thread count), the HTTP threads and the render queue. Parsing is pure; the cgroup root is a
// parameter so tests can point it at a folder of their own.
#pragma once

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

// `swatchd serve` start-up, before the workers exist: reads the quota; when there is one, sets
// the default renders at once / queued (flags parsed afterwards still override them); logs the
// choice on stderr. Returns the CPUs to plan for, from which server/render_stack sizes the
// workers and each worker's LP_NUM_THREADS.
struct HttpConfig;
int apply_cpu_quota(HttpConfig& http);

}  // namespace swatchd::server
