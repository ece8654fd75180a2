// The Vulkan layer of compute/: one headless device and queue, host-visible buffers, compute
// kernels (pipeline + layout), and a recorder that turns a list of dispatches into one
// submission. Every Vulkan object is owned by a Vulkan-Hpp RAII handle.
#pragma once

// Designated initialisers for Vulkan-Hpp structs (also set for the target in CMakeLists.txt).
#ifndef VULKAN_HPP_NO_CONSTRUCTORS
#define VULKAN_HPP_NO_CONSTRUCTORS
#endif
#ifndef VULKAN_HPP_NO_SPACESHIP_OPERATOR
#define VULKAN_HPP_NO_SPACESHIP_OPERATOR
#endif
#include <vulkan/vulkan_raii.hpp>

#include <cstdint>
#include <cstring>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "api/error.hpp"
#include "compute/bindings.hpp"
#include "compute/renderer.hpp"
#include "compute/shader_compiler.hpp"

namespace swatchd::compute {

// A storage buffer bound to host-visible, coherent memory, mapped for its whole life.
// (lavapipe's memory is system RAM; a discrete GPU would want staging copies instead.)
// Its memory may be larger than `size()` (a pooled buffer, Device::recycle); kernels see
// `size()` bytes.
class Buffer {
 public:
  vk::Buffer handle() const { return *buffer_; }
  std::size_t size() const { return size_; }
  std::size_t capacity() const { return capacity_; }
  void* data() const { return mapped_; }
  template <class T>
  T* as() const {
    return static_cast<T*>(mapped_);
  }

 private:
  friend class Device;
  Buffer(vk::raii::Buffer b, vk::raii::DeviceMemory m, void* p, std::size_t s)
      : buffer_(std::move(b)), memory_(std::move(m)), mapped_(p), size_(s), capacity_(s) {}
  vk::raii::Buffer buffer_;
  vk::raii::DeviceMemory memory_;
  void* mapped_;
  std::size_t size_;
  std::size_t capacity_;
};

// Invocations per workgroup (the kernel's SPEC_WORKGROUP_X/Y constants); z is 1.
struct Workgroup {
  std::uint32_t x = 1, y = 1;
};

// Specialization constant values besides the workgroup size (compute/bindings.hpp).
using SpecValues = std::map<SpecConstant, std::int32_t>;

// How to build a kernel: its workgroup, push-constant block and size constants. The storage
// buffers come from the shader itself (compute/shader_interface.hpp).
struct KernelSpec {
  Workgroup workgroup;
  std::uint32_t push_bytes = 0;
  SpecValues constants;
};

// A compute pipeline; its layout has one buffer per binding the shader declares: a storage
// buffer, a uniform texel buffer (RGBA32F) for those in `texel_buffers`, or a uniform buffer
// for those in `uniform_buffers`.
struct Kernel {
  std::string key;
  Workgroup workgroup;
  std::vector<std::uint32_t> buffers;          // binding numbers, ascending
  std::vector<std::uint32_t> texel_buffers;    // those of `buffers` read as texels, ascending
  std::vector<std::uint32_t> uniform_buffers;  // those of `buffers` read as uniforms, ascending
  vk::DescriptorType descriptor_type(std::uint32_t binding) const;
  std::uint32_t push_bytes = 0;
  vk::raii::DescriptorSetLayout set_layout{nullptr};
  vk::raii::PipelineLayout layout{nullptr};
  vk::raii::Pipeline pipeline{nullptr};
};

struct BufferBinding {
  Binding binding;
  const Buffer* buffer = nullptr;
};

struct Dispatch {
  const Kernel* kernel = nullptr;
  std::vector<BufferBinding> buffers;  // exactly the kernel's bindings, by name, in any order
  std::vector<std::uint8_t> push;      // push-constant bytes
  std::uint32_t groups_x = 1, groups_y = 1, groups_z = 1;
};

// Workgroups of `per_group` invocations that cover `n`.
constexpr std::uint32_t groups_for(std::uint64_t n, std::uint32_t per_group) {
  return std::uint32_t((n + per_group - 1) / per_group);
}

template <class T>
std::vector<std::uint8_t> push_bytes(const T& value) {
  std::vector<std::uint8_t> out(sizeof(T));
  std::memcpy(out.data(), &value, sizeof(T));
  return out;
}

class Device {
 public:
  // `cache_dir`: where the VkPipelineCache is kept across restarts (compute/pipeline_cache.hpp);
  // empty: in memory only. `seed_dir`: a read-only folder of the same files, made at build time,
  // read when the cache folder lacks one (empty: none).
  static api::Expected<std::unique_ptr<Device>> create(const std::string& device_substring,
                                                       const std::string& cache_dir = "",
                                                       const std::string& seed_dir = "");

  // A buffer of `bytes` (contents undefined): a recycled one whose capacity fits, else a new
  // one of the next power-of-two capacity. Thread-safe.
  api::Expected<std::unique_ptr<Buffer>> create_buffer(std::size_t bytes);
  // Gives a buffer back for reuse by a later create_buffer: requests reuse their memory rather
  // than allocate and fault in fresh pages. Idle buffers are bounded (max_idle_buffer_bytes;
  // the oldest go first). Thread-safe; null is ignored.
  void recycle(std::unique_ptr<Buffer> buffer);
  std::size_t idle_buffer_bytes() const;
  // The bound on idle buffers (default kDefaultIdleBufferBytes, compute/renderer.hpp); lowering it
  // drops the oldest at once. Thread-safe.
  void set_max_idle_buffer_bytes(std::size_t bytes);
  static constexpr std::size_t kMaxPipelineCacheBytes = std::size_t(256) << 20;

  // Compiles (once per variant and constants) and returns the kernel. Fails if the shader has a
  // specialization constant that `spec` does not set. Thread-safe: callers of one key wait for
  // its single compile; different keys compile concurrently.
  api::Expected<const Kernel*> kernel(const std::string& shader, const Defines& defines,
                                      const KernelSpec& spec);

  // Records the dispatches in order, with a compute->compute memory barrier between
  // consecutive ones, submits them as one command buffer and waits for the fence. Fails
  // (Internal) before recording if a dispatch's buffers are not exactly its kernel's bindings.
  api::Status run(const std::vector<Dispatch>& dispatches);

  const DeviceInfo& info() const { return info_; }
  std::size_t compiled_kernels() const;
  // The folder of the on-disk caches ("" = none) and the pipeline cache file's bytes at start.
  const std::string& cache_dir() const { return cache_dir_; }
  // The folders a kept file is looked for in, in order: the cache folder, then the seed. Each
  // reader takes the first valid file; files are written to the cache folder only.
  std::vector<std::string> cache_read_dirs() const;
  std::size_t pipeline_cache_loaded_bytes() const { return pipeline_cache_loaded_; }
  // Kernels compiled so far, and the time their compiles took (glslang, then the pipeline),
  // summed over compiles that ran at once.
  struct Compiles {
    std::size_t kernels = 0;
    double ms = 0;
  };
  Compiles compiles() const;

 private:
  Device() = default;
  void open_pipeline_cache(const vk::PhysicalDeviceProperties& props);
  api::Expected<std::unique_ptr<Kernel>> build_kernel(
      const std::string& key, const std::string& shader, const Defines& defines,
      const KernelSpec& spec, const std::map<std::uint32_t, std::int32_t>& constants);
  void save_pipeline_cache();                                     // under kernels_mutex_
  void trim_idle(std::vector<std::unique_ptr<Buffer>>& dropped);  // under pool_mutex_

  vk::raii::Context context_;
  vk::raii::Instance instance_{nullptr};
  vk::raii::PhysicalDevice physical_{nullptr};
  vk::raii::Device device_{nullptr};
  vk::raii::Queue queue_{nullptr};
  vk::raii::CommandPool command_pool_{nullptr};
  std::uint32_t queue_family_ = 0;
  std::uint32_t host_memory_type_ = 0;
  DeviceInfo info_;

  mutable std::mutex pool_mutex_;
  std::vector<std::unique_ptr<Buffer>> idle_;  // oldest first
  std::size_t idle_bytes_ = 0;
  std::size_t max_idle_bytes_ = kDefaultIdleBufferBytes;

  std::string cache_dir_;
  std::string seed_dir_;
  std::string pipeline_cache_path_;  // "" when there is no folder
  std::size_t pipeline_cache_loaded_ = 0;
  vk::raii::PipelineCache pipeline_cache_{nullptr};

  mutable std::mutex kernels_mutex_;
  std::map<std::string, std::unique_ptr<Kernel>> kernels_;
  std::map<std::string, std::shared_future<api::Expected<const Kernel*>>> building_;
  double compile_ms_ = 0;  // the compiles of kernels_, under kernels_mutex_
  std::mutex queue_mutex_;
};

}  // namespace swatchd::compute
