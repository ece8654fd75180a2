// CPU quota and memory limit from cgroup files, and the sizes `swatchd serve` derives from them.
#include "server/container_limits.hpp"

#include <sched.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "server/http_server.hpp"

namespace swatchd::server {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

// A whole decimal number, optionally negative, nothing else.
std::optional<long long> parse_int(std::string_view s) {
  s = trim(s);
  long long v = 0;
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return v;
}

CpuQuota limited(long long quota, long long period, std::string source) {
  CpuQuota q;
  q.source = std::move(source);
  if (quota <= 0 || period <= 0) {
    q.error = "quota and period must be positive";
    return q;
  }
  q.cpus = double(quota) / double(period);
  return q;
}

std::optional<std::string> read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  if (!in) return std::nullopt;
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

CpuQuota parse_cpu_max(std::string_view text) {
  text = trim(text);
  const auto space = text.find(' ');
  CpuQuota q;
  q.source = "cpu.max";
  if (space == std::string_view::npos) {
    q.error = "expected \"<quota|max> <period>\"";
    return q;
  }
  const std::string_view quota = text.substr(0, space);
  const auto period = parse_int(text.substr(space + 1));
  if (!period || *period <= 0) {
    q.error = "period is not a positive whole number";
    return q;
  }
  if (quota == "max") return q;
  const auto n = parse_int(quota);
  if (!n) {
    q.error = "quota is neither \"max\" nor a whole number";
    return q;
  }
  return limited(*n, *period, q.source);
}

CpuQuota parse_cfs_quota(std::string_view quota_us, std::string_view period_us) {
  CpuQuota q;
  q.source = "cpu.cfs_quota_us";
  const auto quota = parse_int(quota_us);
  const auto period = parse_int(period_us);
  if (!quota || !period) {
    q.error = "quota or period is not a whole number";
    return q;
  }
  if (*quota == -1) return q;
  return limited(*quota, *period, q.source);
}

CpuQuota read_cpu_quota(const std::filesystem::path& root) {
  if (auto text = read_text(root / "cpu.max")) {
    CpuQuota q = parse_cpu_max(*text);
    q.source = (root / "cpu.max").string();
    return q;
  }
  for (const char* dir : {"cpu", "cpu,cpuacct"}) {
    const auto quota = read_text(root / dir / "cpu.cfs_quota_us");
    const auto period = read_text(root / dir / "cpu.cfs_period_us");
    if (!quota || !period) continue;
    CpuQuota q = parse_cfs_quota(*quota, *period);
    q.source = (root / dir / "cpu.cfs_quota_us").string();
    return q;
  }
  return {};
}

CpuSizing size_for_cpus(const CpuQuota& quota, int online) {
  online = std::max(1, online);
  CpuSizing s;
  // floor, not ceil: more lavapipe threads than the quota only buys CFS throttling.
  s.cpus = quota.cpus ? std::clamp(int(std::floor(*quota.cpus)), 1, online) : online;
  // Batches take the device one at a time; a second admitted render decodes, plans and encodes
  // beside it. The queue holds about four renders per CPU.
  s.max_concurrent = s.cpus >= 2 ? 2 : 1;
  s.max_queued = 4 * s.cpus;
  return s;
}

int apply_cpu_quota(HttpConfig& http) {
  const CpuQuota quota = read_cpu_quota();
  cpu_set_t set;
  const int online = sched_getaffinity(0, sizeof set, &set) == 0 ? CPU_COUNT(&set) : 1;
  if (!quota.error.empty())
    std::fprintf(stderr, "swatchd: ignoring CPU quota in %s: %s\n", quota.source.c_str(),
                 quota.error.c_str());
  const CpuSizing s = size_for_cpus(quota, online);
  if (!quota.cpus) {
    std::fprintf(stderr, "swatchd: no CPU quota (%d CPUs online); default queued %d\n", online,
                 http.max_queued);
    return s.cpus;
  }
  http.max_concurrent_renders = s.max_concurrent;
  http.max_queued = s.max_queued;
  std::fprintf(stderr, "swatchd: CPU quota %.2f (%s) -> plan for %d CPUs, default queued %d\n",
               *quota.cpus, quota.source.c_str(), s.cpus, s.max_queued);
  return s.cpus;
}

MemoryLimit parse_memory_max(std::string_view text) {
  MemoryLimit m;
  m.source = "memory.max";
  text = trim(text);
  if (text == "max") return m;
  const auto n = parse_int(text);
  if (!n || *n <= 0) {
    m.error = "neither \"max\" nor a positive whole number of bytes";
    return m;
  }
  m.bytes = std::uint64_t(*n);
  return m;
}

MemoryLimit read_memory_limit(const std::filesystem::path& root) {
  if (auto text = read_text(root / "memory.max")) {
    MemoryLimit m = parse_memory_max(*text);
    m.source = (root / "memory.max").string();
    return m;
  }
  if (auto text = read_text(root / "memory" / "memory.limit_in_bytes")) {
    MemoryLimit m = parse_memory_max(*text);
    m.source = (root / "memory" / "memory.limit_in_bytes").string();
    // cgroup v1 writes "no limit" as the largest page-aligned signed 64-bit value.
    if (m.bytes && *m.bytes >= (std::uint64_t(1) << 62)) m.bytes.reset();
    return m;
  }
  return {};
}

std::optional<std::uint64_t> worker_memory_share_mb(const MemoryLimit& limit, int workers) {
  if (!limit.bytes) return std::nullopt;
  const std::uint64_t mib = std::uint64_t(1) << 20;
  const std::uint64_t kept = std::min<std::uint64_t>(*limit.bytes / 4, 512 * mib);
  const std::uint64_t share = (*limit.bytes - kept) / std::uint64_t(std::max(1, workers));
  return std::max<std::uint64_t>(share / mib, 128);
}

MemoryLimit apply_memory_limit() {
  const MemoryLimit limit = read_memory_limit();
  if (!limit.error.empty())
    std::fprintf(stderr, "swatchd: ignoring memory limit in %s: %s\n", limit.source.c_str(),
                 limit.error.c_str());
  else if (limit.bytes)
    std::fprintf(stderr, "swatchd: memory limit %llu MiB (%s)\n",
                 static_cast<unsigned long long>(*limit.bytes >> 20), limit.source.c_str());
  return limit;
}

}  // namespace swatchd::server
