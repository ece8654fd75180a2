#include "server/result_cache.hpp"

#include <algorithm>
#include <fstream>
#include <iterator>
#include <random>

#include <nlohmann/json.hpp>

namespace swatchd::server {
namespace {

constexpr const char* kMagic = "swatchd-result 1\n";

bool is_key(const std::string& key) {
  return key.size() == 64 && std::all_of(key.begin(), key.end(), [](char c) {
           return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
         });
}

std::optional<std::string> read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) return std::nullopt;
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return std::nullopt;
  return bytes;
}

// Writes `bytes` to a new file beside `target` and renames it into place: a reader sees the old
// file, the new one or none, never a part (a crash leaves only a ".tmp-" file, removed at scan).
bool write_atomically(const std::filesystem::path& target, const std::string& bytes) {
  static thread_local std::mt19937_64 rng{std::random_device{}()};
  const auto tmp = target.parent_path() / (".tmp-" + std::to_string(rng()));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return false;
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) {
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      return false;
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, target, ec);
  if (ec) std::filesystem::remove(tmp, ec);
  return !ec;
}

}  // namespace

std::uint64_t result_bytes(const CachedResult& r) {
  std::uint64_t n = r.body.size() + r.content_type.size();
  for (const auto& [name, value] : r.headers) n += name.size() + value.size();
  return n;
}

std::string serialize_result(const CachedResult& r) {
  nlohmann::json head = {
      {"content_type", r.content_type}, {"headers", r.headers}, {"body_bytes", r.body.size()}};
  return kMagic + head.dump() + "\n" + r.body;
}

std::optional<CachedResult> parse_result(const std::string& bytes) {
  const std::string magic = kMagic;
  if (bytes.rfind(magic, 0) != 0) return std::nullopt;
  const std::size_t eol = bytes.find('\n', magic.size());
  if (eol == std::string::npos) return std::nullopt;
  const auto head =
      nlohmann::json::parse(bytes.begin() + magic.size(), bytes.begin() + eol, nullptr, false);
  if (!head.is_object() || !head.contains("body_bytes") || !head.contains("content_type") ||
      !head.contains("headers"))
    return std::nullopt;
  CachedResult r;
  try {
    if (head["body_bytes"].get<std::size_t>() != bytes.size() - eol - 1) return std::nullopt;
    r.content_type = head["content_type"].get<std::string>();
    r.headers = head["headers"].get<std::vector<std::pair<std::string, std::string>>>();
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
  r.body = bytes.substr(eol + 1);
  return r;
}

ResultCache::ResultCache(ResultCacheConfig config) : config_(std::move(config)) {
  if (!config_.disk_dir.empty()) scan_disk();
}

std::filesystem::path ResultCache::disk_path(const std::string& key) const {
  return std::filesystem::path(config_.disk_dir) / (key + ".result");
}

// Indexes the files a previous process left, oldest first in the LRU order by modification time,
// removes temporaries and anything that is not a result, then evicts down to the bound.
void ResultCache::scan_disk() {
  std::error_code ec;
  std::filesystem::create_directories(config_.disk_dir, ec);
  std::vector<std::pair<std::filesystem::file_time_type, std::string>> found;
  for (const auto& e : std::filesystem::directory_iterator(config_.disk_dir, ec)) {
    const std::string name = e.path().filename().string();
    const std::string key = name.size() == 71 ? name.substr(0, 64) : "";
    if (name.rfind(".tmp-", 0) == 0) {
      std::filesystem::remove(e.path(), ec);
      continue;
    }
    if (!e.is_regular_file(ec) || !is_key(key) || name.substr(64) != ".result") continue;
    found.emplace_back(e.last_write_time(ec), key);
  }
  std::sort(found.begin(), found.end());  // oldest first; each is pushed to the front
  std::lock_guard lock(mutex_);
  for (const auto& [time, key] : found) {
    const auto size = std::filesystem::file_size(disk_path(key), ec);
    if (ec) continue;
    disk_lru_.push_front(key);
    disk_[key] = DiskEntry{size, disk_lru_.begin()};
    stats_.disk_bytes += size;
  }
  while (stats_.disk_bytes > config_.disk_bytes && !disk_lru_.empty()) {
    const std::string victim = disk_lru_.back();
    stats_.disk_bytes -= disk_[victim].bytes;
    disk_.erase(victim);
    disk_lru_.pop_back();
    std::filesystem::remove(disk_path(victim), ec);
  }
}

std::optional<CachedResult> ResultCache::get(const std::string& key) {
  if (!is_key(key)) return std::nullopt;
  {
    std::lock_guard lock(mutex_);
    if (auto it = memory_.find(key); it != memory_.end()) {
      memory_lru_.splice(memory_lru_.begin(), memory_lru_, it->second.lru);
      ++stats_.hits;
      return *it->second.result;
    }
    const auto d = disk_.find(key);
    if (d == disk_.end()) {
      ++stats_.misses;
      return std::nullopt;
    }
    disk_lru_.splice(disk_lru_.begin(), disk_lru_, d->second.lru);
  }
  auto result = read_disk(key);
  std::lock_guard lock(mutex_);
  if (!result) {
    ++stats_.misses;
    return std::nullopt;
  }
  ++stats_.hits;
  ++stats_.disk_hits;
  put_memory(key, std::make_shared<const CachedResult>(*result));
  return result;
}

std::optional<CachedResult> ResultCache::read_disk(const std::string& key) {
  const auto bytes = read_file(disk_path(key));
  auto result = bytes ? parse_result(*bytes) : std::nullopt;
  if (!result) {  // gone or damaged: forget it
    std::lock_guard lock(mutex_);
    if (auto d = disk_.find(key); d != disk_.end()) {
      stats_.disk_bytes -= d->second.bytes;
      disk_lru_.erase(d->second.lru);
      disk_.erase(d);
    }
    std::error_code ec;
    std::filesystem::remove(disk_path(key), ec);
    return std::nullopt;
  }
  std::error_code ec;  // the modification time is the LRU order the next process starts from
  std::filesystem::last_write_time(disk_path(key), std::filesystem::file_time_type::clock::now(),
                                   ec);
  return result;
}

void ResultCache::put(const std::string& key, const CachedResult& result) {
  if (!is_key(key)) return;
  {
    std::lock_guard lock(mutex_);
    ++stats_.stores;
    put_memory(key, std::make_shared<const CachedResult>(result));
  }
  if (!config_.disk_dir.empty()) put_disk(key, result);
}

// Under mutex_.
void ResultCache::put_memory(const std::string& key, std::shared_ptr<const CachedResult> result) {
  const std::uint64_t bytes = result_bytes(*result);
  if (bytes > config_.memory_bytes) return;
  if (auto it = memory_.find(key); it != memory_.end()) {
    stats_.memory_bytes -= it->second.bytes;
    memory_lru_.erase(it->second.lru);
    memory_.erase(it);
  }
  while (stats_.memory_bytes + bytes > config_.memory_bytes && !memory_lru_.empty()) {
    const std::string victim = memory_lru_.back();
    stats_.memory_bytes -= memory_[victim].bytes;
    memory_.erase(victim);
    memory_lru_.pop_back();
    ++stats_.evictions;
  }
  memory_lru_.push_front(key);
  memory_[key] = MemoryEntry{std::move(result), bytes, memory_lru_.begin()};
  stats_.memory_bytes += bytes;
}

void ResultCache::put_disk(const std::string& key, const CachedResult& result) {
  const std::string bytes = serialize_result(result);
  if (bytes.size() > config_.disk_bytes) return;
  if (!write_atomically(disk_path(key), bytes)) return;  // a full disk costs a miss, no more
  std::lock_guard lock(mutex_);
  if (auto d = disk_.find(key); d != disk_.end()) {
    stats_.disk_bytes -= d->second.bytes;
    disk_lru_.erase(d->second.lru);
    disk_.erase(d);
  }
  disk_lru_.push_front(key);
  disk_[key] = DiskEntry{bytes.size(), disk_lru_.begin()};
  stats_.disk_bytes += bytes.size();
  std::error_code ec;
  while (stats_.disk_bytes > config_.disk_bytes && disk_lru_.size() > 1) {
    const std::string victim = disk_lru_.back();
    stats_.disk_bytes -= disk_[victim].bytes;
    disk_.erase(victim);
    disk_lru_.pop_back();
    std::filesystem::remove(disk_path(victim), ec);
    ++stats_.evictions;
  }
}

ResultCacheStats ResultCache::stats() const {
  std::lock_guard lock(mutex_);
  ResultCacheStats s = stats_;
  s.memory_entries = memory_.size();
  s.disk_entries = disk_.size();
  return s;
}

}  // namespace swatchd::server
