// The result cache: encoded answers of POST /v1/swatches by content key
// (server/result_cache_key.hpp). An LRU in memory bounded in bytes, and optionally a directory
// that survives restarts, bounded in bytes too, written atomically (a temporary file renamed
// into place). Thread-safe. Design and the HTTP side: docs/result-cache.md.
#pragma once

#include <cstdint>
#include <filesystem>
#include <list>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace swatchd::server {

// What a hit answers with: the body and the headers the render computed (Swatch-*).
struct CachedResult {
  std::string body;
  std::string content_type;
  std::vector<std::pair<std::string, std::string>> headers;
};

struct ResultCacheConfig {
  std::uint64_t memory_bytes = 0;  // 0: nothing is kept in memory
  std::string disk_dir;            // empty: no disk level
  std::uint64_t disk_bytes = 0;    // bound of the files in disk_dir
};

struct ResultCacheStats {
  std::uint64_t hits = 0, misses = 0, stores = 0, disk_hits = 0, evictions = 0;
  std::uint64_t memory_bytes = 0, memory_entries = 0, disk_bytes = 0, disk_entries = 0;
};

class ResultCache {
 public:
  explicit ResultCache(ResultCacheConfig config);  // scans disk_dir (creating it if absent)

  // The result of `key` (64 lower-case hex digits), from memory or else from disk; counts a hit
  // or a miss. A disk hit is promoted to memory.
  std::optional<CachedResult> get(const std::string& key);
  void put(const std::string& key, const CachedResult& result);

  ResultCacheStats stats() const;
  const ResultCacheConfig& config() const { return config_; }

 private:
  struct MemoryEntry {
    std::shared_ptr<const CachedResult> result;
    std::uint64_t bytes = 0;
    std::list<std::string>::iterator lru;
  };
  struct DiskEntry {
    std::uint64_t bytes = 0;
    std::list<std::string>::iterator lru;
  };

  void put_memory(const std::string& key, std::shared_ptr<const CachedResult> result);
  void put_disk(const std::string& key, const CachedResult& result);
  std::optional<CachedResult> read_disk(const std::string& key);
  void scan_disk();
  std::filesystem::path disk_path(const std::string& key) const;

  ResultCacheConfig config_;
  mutable std::mutex mutex_;
  std::list<std::string> memory_lru_, disk_lru_;  // most recent first
  std::unordered_map<std::string, MemoryEntry> memory_;
  std::unordered_map<std::string, DiskEntry> disk_;
  ResultCacheStats stats_;
};

// The bytes an entry takes: body, content type and headers.
std::uint64_t result_bytes(const CachedResult& r);

// A cached result as one file's bytes, and back (nullopt when the bytes are not one).
std::string serialize_result(const CachedResult& r);
std::optional<CachedResult> parse_result(const std::string& bytes);

}  // namespace swatchd::server
