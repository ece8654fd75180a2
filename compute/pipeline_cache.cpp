#include "compute/pipeline_cache.hpp"

#include <elf.h>
#include <link.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace swatchd::compute {

std::string pipeline_cache_dir(const std::function<const char*(const char*)>& env) {
  if (const char* dir = env("SWATCHD_PIPELINE_CACHE_DIR"))
    return std::string(dir) == "none" ? std::string() : std::string(dir);
  if (const char* xdg = env("XDG_CACHE_HOME"); xdg && *xdg) return std::string(xdg) + "/swatchd";
  if (const char* home = env("HOME"); home && *home) return std::string(home) + "/.cache/swatchd";
  return {};
}

std::string seed_cache_dir(const std::function<const char*(const char*)>& env,
                           const std::string& exe) {
  if (const char* dir = env("SWATCHD_SEED_DIR"))
    return std::string(dir) == "none" ? std::string() : std::string(dir);
  if (exe.empty()) return {};
  const std::filesystem::path bin = std::filesystem::path(exe).parent_path();
  for (const std::filesystem::path& dir :
       {bin / "swatchd-seed", bin.parent_path() / "share" / "swatchd" / "seed"}) {
    std::error_code ec;
    if (std::filesystem::is_directory(dir, ec)) return dir.string();
  }
  return {};
}

std::string running_executable() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.string();
}

bool pipeline_cache_header_matches(const std::vector<std::uint8_t>& data,
                                   const PipelineCacheIdentity& id) {
  // VkPipelineCacheHeaderVersionOne: length, version (1), vendorID, deviceID (4 bytes each),
  // then the 16-byte UUID.
  constexpr std::size_t kHeader = 16 + 16;
  if (data.size() < kHeader) return false;
  std::uint32_t words[4];
  std::memcpy(words, data.data(), sizeof words);
  return words[0] >= kHeader && words[0] <= data.size() && words[1] == 1u &&
         words[2] == id.vendor && words[3] == id.device &&
         std::memcmp(data.data() + 16, id.uuid.data(), id.uuid.size()) == 0;
}

std::optional<std::vector<std::uint8_t>> read_cache_file(const std::string& path,
                                                         std::size_t max_bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0 || std::size_t(size) > max_bytes) return std::nullopt;
  std::vector<std::uint8_t> data(static_cast<std::size_t>(size));
  in.seekg(0);
  if (!in.read(reinterpret_cast<char*>(data.data()), size)) return std::nullopt;
  return data;
}

bool write_cache_file(const std::string& path, const void* data, std::size_t bytes) {
  std::error_code ec;
  std::filesystem::create_directories(std::filesystem::path(path).parent_path(), ec);
  const std::string tmp = path + ".tmp" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return false;
    out.write(static_cast<const char*>(data), std::streamsize(bytes));
    if (!out.flush()) {
      std::filesystem::remove(tmp, ec);
      return false;
    }
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) std::filesystem::remove(tmp, ec);
  return !ec;
}

std::string pipeline_cache_file_name(const PipelineCacheIdentity& id) {
  char head[48];
  std::snprintf(head, sizeof head, "pipelines-%04x-%04x-", id.vendor, id.device);
  std::string name = head;
  for (std::uint8_t b : id.uuid) {
    char hex[3];
    std::snprintf(hex, sizeof hex, "%02x", b);
    name += hex;
  }
  return name + ".bin";
}

std::uint64_t fnv1a(const void* data, std::size_t bytes, std::uint64_t seed) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  std::uint64_t h = seed;
  for (std::size_t i = 0; i < bytes; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

std::uint64_t checksum64(const void* data, std::size_t bytes, std::uint64_t seed) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  std::uint64_t h = seed;
  std::size_t i = 0;
  for (; i + 8 <= bytes; i += 8) {
    std::uint64_t w;
    std::memcpy(&w, p + i, sizeof w);
    h = (h ^ w) * 1099511628211ull;
  }
  return fnv1a(p + i, bytes - i, h);
}

namespace {

// The NT_GNU_BUILD_ID note among the PT_NOTE segments of the first object dl_iterate_phdr
// reports, which is the program itself.
int find_build_id(dl_phdr_info* info, std::size_t, void* out) {
  auto& id = *static_cast<std::string*>(out);
  for (int i = 0; i < info->dlpi_phnum && id.empty(); ++i) {
    const ElfW(Phdr)& ph = info->dlpi_phdr[i];
    if (ph.p_type != PT_NOTE) continue;
    const std::size_t align = ph.p_align == 8 ? 8 : 4;
    const auto pad = [align](std::size_t n) { return (n + align - 1) / align * align; };
    const char* p = reinterpret_cast<const char*>(info->dlpi_addr + ph.p_vaddr);
    const char* end = p + ph.p_memsz;
    while (std::size_t(end - p) >= sizeof(ElfW(Nhdr))) {
      ElfW(Nhdr) note;
      std::memcpy(&note, p, sizeof note);
      const char* name = p + sizeof note;
      if (std::size_t(end - name) < pad(note.n_namesz)) break;
      const char* desc = name + pad(note.n_namesz);
      if (std::size_t(end - desc) < note.n_descsz) break;
      if (note.n_type == NT_GNU_BUILD_ID && note.n_namesz == 4 &&
          std::memcmp(name, "GNU", 4) == 0) {
        for (std::size_t b = 0; b < note.n_descsz; ++b) {
          char hex[3];
          std::snprintf(hex, sizeof hex, "%02x", unsigned(std::uint8_t(desc[b])));
          id += hex;
        }
        break;
      }
      if (std::size_t(end - desc) < pad(note.n_descsz)) break;
      p = desc + pad(note.n_descsz);
    }
  }
  return 1;  // the program only, not the libraries after it
}

}  // namespace

const std::string& program_build_id() {
  static const std::string id = [] {
    std::string out;
    dl_iterate_phdr(find_build_id, &out);
    return out;
  }();
  return id;
}

}  // namespace swatchd::compute
