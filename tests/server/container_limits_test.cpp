// The cgroup CPU quota and memory limit parsers, the file lookup (on a folder the test writes)
// and the sizing from them.
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "server/container_limits.hpp"

namespace {

using namespace swatchd::server;
namespace fs = std::filesystem;

TEST(CpuMax, MaxMeansNoLimit) {
  const CpuQuota q = parse_cpu_max("max 100000\n");
  EXPECT_FALSE(q.cpus.has_value());
  EXPECT_EQ(q.error, "");
}

TEST(CpuMax, QuotaOverPeriodIsCpus) {
  const CpuQuota q = parse_cpu_max("150000 100000\n");
  ASSERT_TRUE(q.cpus.has_value());
  EXPECT_DOUBLE_EQ(*q.cpus, 1.5);
  EXPECT_DOUBLE_EQ(*parse_cpu_max("50000 100000").cpus, 0.5);
}

TEST(CpuMax, MalformedTextIsAnErrorNotALimit) {
  for (const char* bad : {"", "max", "150000", "abc 100000", "150000 0", "150000 -5", "1.5 1",
                          "-100 100000", "150000 100000 7"}) {
    const CpuQuota q = parse_cpu_max(bad);
    EXPECT_FALSE(q.cpus.has_value()) << bad;
    EXPECT_NE(q.error, "") << bad;
  }
}

TEST(CfsQuota, MinusOneMeansNoLimit) {
  const CpuQuota q = parse_cfs_quota("-1\n", "100000\n");
  EXPECT_FALSE(q.cpus.has_value());
  EXPECT_EQ(q.error, "");
}

TEST(CfsQuota, QuotaOverPeriodIsCpus) {
  EXPECT_DOUBLE_EQ(*parse_cfs_quota("200000", "100000").cpus, 2.0);
  EXPECT_NE(parse_cfs_quota("x", "100000").error, "");
  EXPECT_NE(parse_cfs_quota("100000", "0").error, "");
}

class CgroupFolder : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("swatchd_cgroup_" + std::to_string(getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }
  void write(const fs::path& rel, const std::string& text) {
    fs::create_directories((root_ / rel).parent_path());
    std::ofstream(root_ / rel) << text;
  }
  fs::path root_;
};

TEST_F(CgroupFolder, ReadsCgroupV2CpuMax) {
  write("cpu.max", "250000 100000\n");
  const CpuQuota q = read_cpu_quota(root_);
  ASSERT_TRUE(q.cpus.has_value());
  EXPECT_DOUBLE_EQ(*q.cpus, 2.5);
  EXPECT_EQ(q.source, (root_ / "cpu.max").string());
}

TEST_F(CgroupFolder, CgroupV2TakesPrecedenceOverV1) {
  write("cpu.max", "max 100000\n");
  write("cpu/cpu.cfs_quota_us", "100000\n");
  write("cpu/cpu.cfs_period_us", "100000\n");
  EXPECT_FALSE(read_cpu_quota(root_).cpus.has_value());
}

TEST_F(CgroupFolder, FallsBackToCgroupV1Files) {
  write("cpu,cpuacct/cpu.cfs_quota_us", "300000\n");
  write("cpu,cpuacct/cpu.cfs_period_us", "100000\n");
  const CpuQuota q = read_cpu_quota(root_);
  ASSERT_TRUE(q.cpus.has_value());
  EXPECT_DOUBLE_EQ(*q.cpus, 3.0);
}

TEST_F(CgroupFolder, NoFilesMeansNoLimitAndNoSource) {
  const CpuQuota q = read_cpu_quota(root_);
  EXPECT_FALSE(q.cpus.has_value());
  EXPECT_EQ(q.source, "");
  EXPECT_EQ(q.error, "");
}

TEST(MemoryMax, MaxMeansNoLimitAndBytesAreTheLimit) {
  EXPECT_FALSE(parse_memory_max("max\n").bytes.has_value());
  const MemoryLimit m = parse_memory_max("2147483648\n");
  ASSERT_TRUE(m.bytes.has_value());
  EXPECT_EQ(*m.bytes, 2147483648u);
  EXPECT_EQ(m.error, "");
}

TEST(MemoryMax, MalformedTextIsAnErrorNotALimit) {
  for (const char* text : {"", "2G", "-1", "0", "12 34"}) {
    const MemoryLimit m = parse_memory_max(text);
    EXPECT_FALSE(m.bytes.has_value()) << text;
    EXPECT_FALSE(m.error.empty()) << text;
  }
}

TEST_F(CgroupFolder, ReadsCgroupV2MemoryMaxThenV1AndV1sNoLimitValue) {
  EXPECT_FALSE(read_memory_limit(root_).bytes.has_value());
  write("memory/memory.limit_in_bytes", "9223372036854771712\n");  // v1's "no limit"
  EXPECT_FALSE(read_memory_limit(root_).bytes.has_value());
  write("memory/memory.limit_in_bytes", "1073741824\n");
  EXPECT_EQ(read_memory_limit(root_).bytes.value_or(0), 1073741824u);
  write("memory.max", "2147483648\n");
  const MemoryLimit m = read_memory_limit(root_);
  EXPECT_EQ(m.bytes.value_or(0), 2147483648u);
  EXPECT_EQ(m.source, (root_ / "memory.max").string());
}

TEST(MemoryShare, TheWorkersTogetherStayUnderTheLimitWithRoomForTheHttpProcess) {
  EXPECT_FALSE(worker_memory_share_mb({}, 2).has_value());
  for (std::uint64_t mib : {512u, 1024u, 2048u, 4096u, 16384u}) {
    for (int workers : {1, 2, 4}) {
      MemoryLimit limit;
      limit.bytes = mib << 20;
      const std::uint64_t share = worker_memory_share_mb(limit, workers).value();
      const std::uint64_t kept = std::min<std::uint64_t>(mib / 4, 512);
      EXPECT_GE(share, 128u);
      if (share > 128) {  // above the floor: the workers and the HTTP process fit the limit
        EXPECT_LE(share * std::uint64_t(workers) + kept, mib) << mib << " MiB, " << workers;
      }
      EXPECT_GE(share * std::uint64_t(workers) + kept + std::uint64_t(workers), mib)
          << "memory left unused: " << mib << " MiB, " << workers;
    }
  }
  MemoryLimit two_gib;
  two_gib.bytes = std::uint64_t(2048) << 20;
  EXPECT_EQ(worker_memory_share_mb(two_gib, 2).value(), 768u);  // deploy/k8s: 2 GiB, 2 workers
}

TEST(CpuSizing, FloorsTheQuotaAndKeepsAtLeastOneCpu) {
  CpuQuota q;
  q.cpus = 2.9;
  EXPECT_EQ(size_for_cpus(q, 16).cpus, 2);
  q.cpus = 0.25;
  const CpuSizing small = size_for_cpus(q, 16);
  EXPECT_EQ(small.cpus, 1);
  EXPECT_EQ(small.max_concurrent, 1);
  EXPECT_EQ(small.max_queued, 4);
}

TEST(CpuSizing, NeverPlansForMoreCpusThanOnline) {
  CpuQuota q;
  q.cpus = 8;
  EXPECT_EQ(size_for_cpus(q, 2).cpus, 2);
  EXPECT_EQ(size_for_cpus(CpuQuota{}, 6).cpus, 6);  // no quota: every online CPU
}

TEST(CpuSizing, QueueGrowsWithCpusAndTwoRendersAdmittedFromTwoCpus) {
  CpuQuota q;
  q.cpus = 4;
  const CpuSizing s = size_for_cpus(q, 64);
  EXPECT_EQ(s.max_concurrent, 2);
  EXPECT_EQ(s.max_queued, 16);
}

}  // namespace
