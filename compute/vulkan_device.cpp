#include "compute/vulkan_device.hpp"

#include <algorithm>
#include <chrono>
#include <future>
#include <optional>

#include "compute/fault_injection.hpp"
#include "compute/pipeline_cache.hpp"
#include "compute/shader_interface.hpp"
#include "compute/spirv_cache.hpp"

namespace swatchd::compute {
namespace {

api::ApiError vulkan_error(const std::string& what, const std::exception& e) {
  return api::make_error(api::ErrorCode::RenderFailed, what + ": " + e.what());
}

std::string version_string(std::uint32_t v) {
  return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) +
         "." + std::to_string(VK_API_VERSION_PATCH(v));
}

// Vulkan's least maxUniformBufferRange: a uniform buffer every device can bind whole.
constexpr std::size_t kMaxUniformBufferBytes = 16384;

// A dispatch binds a buffer to each binding its kernel declares, and to nothing else; a uniform
// buffer no larger than every device binds.
api::Status check_bindings(const Dispatch& d) {
  std::vector<std::uint32_t> given;
  for (const BufferBinding& b : d.buffers) {
    if (!b.buffer)
      return api::make_error(api::ErrorCode::Internal, d.kernel->key + ": no buffer for " +
                                                           binding_name(std::uint32_t(b.binding)));
    given.push_back(std::uint32_t(b.binding));
  }
  for (const BufferBinding& b : d.buffers)
    if (d.kernel->descriptor_type(std::uint32_t(b.binding)) == vk::DescriptorType::eUniformBuffer &&
        b.buffer->size() > kMaxUniformBufferBytes)
      return api::make_error(api::ErrorCode::Internal, d.kernel->key + ": the uniform buffer for " +
                                                           binding_name(std::uint32_t(b.binding)) +
                                                           " is over 16 KiB");
  std::sort(given.begin(), given.end());
  if (given == d.kernel->buffers) return api::ok_status();
  for (std::uint32_t b : d.kernel->buffers)
    if (!std::binary_search(given.begin(), given.end(), b))
      return api::make_error(api::ErrorCode::Internal,
                             d.kernel->key + ": no buffer for " + binding_name(b));
  return api::make_error(api::ErrorCode::Internal,
                         d.kernel->key +
                             ": a buffer for a binding the shader does not declare, "
                             "or one binding given twice");
}

}  // namespace

vk::DescriptorType Kernel::descriptor_type(std::uint32_t binding) const {
  if (std::binary_search(texel_buffers.begin(), texel_buffers.end(), binding))
    return vk::DescriptorType::eUniformTexelBuffer;
  if (std::binary_search(uniform_buffers.begin(), uniform_buffers.end(), binding))
    return vk::DescriptorType::eUniformBuffer;
  return vk::DescriptorType::eStorageBuffer;
}

api::Expected<std::unique_ptr<Device>> Device::create(const std::string& device_substring,
                                                      const std::string& cache_dir,
                                                      const std::string& seed_dir) {
  if (auto fault = injected_fault(Fault::Device)) return *fault;  // tests: SWATCHD_FAULT=device
  std::unique_ptr<Device> d(new Device());
  d->cache_dir_ = cache_dir;
  d->seed_dir_ = seed_dir;
  try {
    vk::ApplicationInfo app{.pApplicationName = "swatchd",
                            .applicationVersion = 1,
                            .pEngineName = "swatchd",
                            .engineVersion = 1,
                            .apiVersion = VK_API_VERSION_1_2};
    // Headless: no surface or window-system extension is requested.
    vk::InstanceCreateInfo instance_info{.pApplicationInfo = &app};
    d->instance_ = vk::raii::Instance(d->context_, instance_info);

    vk::raii::PhysicalDevices devices(d->instance_);
    std::string seen;
    for (auto& pd : devices) {
      const auto props = pd.getProperties();
      const std::string name = props.deviceName.data();
      seen += (seen.empty() ? "" : ", ") + name;
      if (!device_substring.empty() && name.find(device_substring) == std::string::npos) continue;
      const auto families = pd.getQueueFamilyProperties();
      for (std::uint32_t i = 0; i < families.size(); ++i) {
        if (families[i].queueFlags & vk::QueueFlagBits::eCompute) {
          d->physical_ = std::move(pd);
          d->queue_family_ = i;
          break;
        }
      }
      if (*d->physical_) break;
    }
    if (!*d->physical_) {
      std::string why = device_substring.empty()
                            ? "no Vulkan device with a compute queue"
                            : "no Vulkan device whose name contains '" + device_substring +
                                  "' (SWATCHD_VK_DEVICE) has a compute queue";
      return api::make_error(api::ErrorCode::NotReady,
                             why + "; devices seen: [" + seen +
                                 "]. Install mesa-vulkan-drivers (lavapipe) with "
                                 "deploy/install-deps.sh");
    }

    const auto features = d->physical_.getFeatures();
    vk::PhysicalDeviceFeatures enabled{};
    enabled.shaderFloat64 = features.shaderFloat64;
    const float priority = 1.0f;
    vk::DeviceQueueCreateInfo queue_info{
        .queueFamilyIndex = d->queue_family_, .queueCount = 1, .pQueuePriorities = &priority};
    vk::DeviceCreateInfo device_info{
        .queueCreateInfoCount = 1, .pQueueCreateInfos = &queue_info, .pEnabledFeatures = &enabled};
    d->device_ = vk::raii::Device(d->physical_, device_info);
    d->queue_ = vk::raii::Queue(d->device_, d->queue_family_, 0);
    d->command_pool_ = vk::raii::CommandPool(
        d->device_,
        vk::CommandPoolCreateInfo{.flags = vk::CommandPoolCreateFlagBits::eResetCommandBuffer,
                                  .queueFamilyIndex = d->queue_family_});

    const auto memory = d->physical_.getMemoryProperties();
    const auto wanted =
        vk::MemoryPropertyFlagBits::eHostVisible | vk::MemoryPropertyFlagBits::eHostCoherent;
    bool found = false;
    for (std::uint32_t i = 0; i < memory.memoryTypeCount; ++i) {
      if ((memory.memoryTypes[i].propertyFlags & wanted) == wanted) {
        d->host_memory_type_ = i;
        found = true;
        break;
      }
    }
    if (!found)
      return api::make_error(api::ErrorCode::NotReady,
                             "the Vulkan device has no host-visible coherent memory");

    const auto props = d->physical_.getProperties();
    auto chain =
        d->physical_
            .getProperties2<vk::PhysicalDeviceProperties2, vk::PhysicalDeviceDriverProperties>();
    const auto& drv = chain.get<vk::PhysicalDeviceDriverProperties>();
    d->info_.device_name = props.deviceName.data();
    d->info_.driver_name = drv.driverName.data();
    d->info_.driver_info = drv.driverInfo.data();
    d->info_.api_version = version_string(props.apiVersion);
    d->info_.max_workgroup_count_z = props.limits.maxComputeWorkGroupCount[2];
    d->info_.max_storage_buffer_range = props.limits.maxStorageBufferRange;
    d->info_.shader_float64 = features.shaderFloat64 == VK_TRUE;
    d->open_pipeline_cache(props);
  } catch (const std::exception& e) {
    return api::make_error(api::ErrorCode::NotReady,
                           std::string("Vulkan initialisation failed: ") + e.what() +
                               ". Install mesa-vulkan-drivers (lavapipe) with "
                               "deploy/install-deps.sh");
  }
  return d;
}

api::Expected<std::unique_ptr<Buffer>> Device::create_buffer(std::size_t bytes) {
  bytes = std::max<std::size_t>(bytes, 16);
  if (auto fault = injected_fault(Fault::Alloc)) return *fault;  // tests: SWATCHD_FAULT=alloc
  std::size_t capacity = 64;
  while (capacity < bytes) capacity *= 2;
  {
    // An idle buffer of the same power-of-two capacity, the oldest first.
    std::lock_guard<std::mutex> lock(pool_mutex_);
    std::size_t best = idle_.size();
    for (std::size_t i = 0; i < idle_.size(); ++i)
      if (idle_[i]->capacity_ == capacity) {
        best = i;
        break;
      }
    if (best < idle_.size()) {
      std::unique_ptr<Buffer> b = std::move(idle_[best]);
      idle_.erase(idle_.begin() + std::ptrdiff_t(best));
      idle_bytes_ -= b->capacity_;
      b->size_ = bytes;
      return b;
    }
  }
  try {
    vk::raii::Buffer buffer(
        device_, vk::BufferCreateInfo{.size = capacity,
                                      .usage = vk::BufferUsageFlagBits::eStorageBuffer |
                                               vk::BufferUsageFlagBits::eUniformTexelBuffer |
                                               vk::BufferUsageFlagBits::eUniformBuffer,
                                      .sharingMode = vk::SharingMode::eExclusive});
    const auto req = buffer.getMemoryRequirements();
    if (!(req.memoryTypeBits & (1u << host_memory_type_)))
      return api::make_error(api::ErrorCode::RenderFailed,
                             "storage buffers cannot live in host-visible memory on this device");
    vk::raii::DeviceMemory memory(
        device_,
        vk::MemoryAllocateInfo{.allocationSize = req.size, .memoryTypeIndex = host_memory_type_});
    buffer.bindMemory(*memory, 0);
    void* mapped = memory.mapMemory(0, capacity);
    std::unique_ptr<Buffer> b(new Buffer(std::move(buffer), std::move(memory), mapped, capacity));
    b->size_ = bytes;
    return b;
  } catch (const std::exception& e) {
    return vulkan_error("allocating a " + std::to_string(bytes) + "-byte buffer", e);
  }
}

void Device::recycle(std::unique_ptr<Buffer> buffer) {
  if (!buffer) return;
  std::vector<std::unique_ptr<Buffer>> dropped;  // freed outside the lock
  std::lock_guard<std::mutex> lock(pool_mutex_);
  if (buffer->capacity_ > max_idle_bytes_) {
    dropped.push_back(std::move(buffer));
    return;
  }
  idle_bytes_ += buffer->capacity_;
  idle_.push_back(std::move(buffer));
  trim_idle(dropped);
}

void Device::set_max_idle_buffer_bytes(std::size_t bytes) {
  std::vector<std::unique_ptr<Buffer>> dropped;
  std::lock_guard<std::mutex> lock(pool_mutex_);
  max_idle_bytes_ = bytes;
  trim_idle(dropped);
}

void Device::trim_idle(std::vector<std::unique_ptr<Buffer>>& dropped) {
  while (idle_bytes_ > max_idle_bytes_) {
    idle_bytes_ -= idle_.front()->capacity_;
    dropped.push_back(std::move(idle_.front()));
    idle_.erase(idle_.begin());
  }
}

std::size_t Device::idle_buffer_bytes() const {
  std::lock_guard<std::mutex> lock(pool_mutex_);
  return idle_bytes_;
}

namespace {

// "swatch.comp|MODEL_GLTF=1|#0=8|#1=8|#2=65": the variant key plus the constants ('#' cannot
// start a define name, so the two parts never collide).
std::string kernel_key(const std::string& shader, const Defines& defines,
                       const std::map<std::uint32_t, std::int32_t>& constants) {
  std::string key = variant_key(shader, defines);
  for (const auto& [id, value] : constants)
    key += "|#" + std::to_string(id) + "=" + std::to_string(value);
  return key;
}

}  // namespace

api::Expected<const Kernel*> Device::kernel(const std::string& shader, const Defines& defines,
                                            const KernelSpec& spec) {
  std::map<std::uint32_t, std::int32_t> constants;
  constants[std::uint32_t(SpecConstant::WorkgroupX)] = std::int32_t(spec.workgroup.x);
  constants[std::uint32_t(SpecConstant::WorkgroupY)] = std::int32_t(spec.workgroup.y);
  for (const auto& [id, value] : spec.constants) constants[std::uint32_t(id)] = value;
  const std::string key = kernel_key(shader, defines, constants);
  // One compile per key; different keys compile at once (split_sum compiles a batch's variants
  // in parallel), so the lock is not held while glslang and the driver work.
  std::promise<api::Expected<const Kernel*>> promise;
  std::shared_future<api::Expected<const Kernel*>> pending;
  {
    std::lock_guard<std::mutex> lock(kernels_mutex_);
    if (auto it = kernels_.find(key); it != kernels_.end()) return it->second.get();
    if (auto it = building_.find(key); it != building_.end()) {
      pending = it->second;
    } else {
      building_.emplace(key, promise.get_future().share());
    }
  }
  if (pending.valid()) return pending.get();
  // Whatever happens, the key leaves building_ and its waiters get an answer.
  api::Expected<std::unique_ptr<Kernel>> built =
      api::make_error(api::ErrorCode::Internal, "compiling " + key + " threw");
  const auto t_compile = std::chrono::steady_clock::now();
  try {
    built = build_kernel(key, shader, defines, spec, constants);
  } catch (const std::exception& e) {
    built = api::make_error(api::ErrorCode::RenderFailed, "compiling " + key + ": " + e.what());
  }
  const double compile_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_compile)
          .count();
  api::Expected<const Kernel*> out = api::make_error(api::ErrorCode::Internal, "");
  {
    std::lock_guard<std::mutex> lock(kernels_mutex_);
    building_.erase(key);
    if (built) {
      out = built->get();
      kernels_.emplace(key, std::move(*built));
      compile_ms_ += compile_ms;
      save_pipeline_cache();
    } else {
      out = built.error();
    }
  }
  promise.set_value(out);
  return out;
}

api::Expected<std::unique_ptr<Kernel>> Device::build_kernel(
    const std::string& key, const std::string& shader, const Defines& defines,
    const KernelSpec& spec, const std::map<std::uint32_t, std::int32_t>& constants) {
  // The module from the cache folder if an earlier start compiled it (not while a shader fault
  // is injected: the tests count on meeting it), else glslang's, stored for the next start.
  const std::string variant = variant_key(shader, defines);
  std::optional<std::vector<std::uint32_t>> spirv;
  if (!fault_active(Fault::Shader))
    for (const std::string& dir : cache_read_dirs())
      if ((spirv = load_cached_spirv(dir, variant))) break;
  if (!spirv) {
    auto compiled = compile_compute_shader(shader, defines);
    if (!compiled) return compiled.error();
    store_cached_spirv(cache_dir_, variant, *compiled);
    spirv = std::move(*compiled);
  }
  auto interface = read_shader_interface(*spirv, shader);
  if (!interface) return interface.error();
  for (std::uint32_t id : interface->spec_constants)
    if (!constants.count(id))
      return api::make_error(
          api::ErrorCode::Internal,
          "shader " + shader + " has specialization constant " + std::to_string(id) + ", not set");
  auto k = std::make_unique<Kernel>();
  k->key = key;
  k->workgroup = spec.workgroup;
  k->buffers = interface->buffers;
  k->texel_buffers = interface->texel_buffers;
  k->uniform_buffers = interface->uniform_buffers;
  k->push_bytes = spec.push_bytes;
  try {
    std::vector<vk::DescriptorSetLayoutBinding> bindings;
    for (std::uint32_t b : k->buffers)
      bindings.push_back({.binding = b,
                          .descriptorType = k->descriptor_type(b),
                          .descriptorCount = 1,
                          .stageFlags = vk::ShaderStageFlagBits::eCompute});
    k->set_layout = vk::raii::DescriptorSetLayout(
        device_, vk::DescriptorSetLayoutCreateInfo{
                     .bindingCount = static_cast<std::uint32_t>(bindings.size()),
                     .pBindings = bindings.data()});
    vk::PushConstantRange range{
        .stageFlags = vk::ShaderStageFlagBits::eCompute, .offset = 0, .size = spec.push_bytes};
    vk::DescriptorSetLayout set_layout = *k->set_layout;
    k->layout = vk::raii::PipelineLayout(
        device_, vk::PipelineLayoutCreateInfo{.setLayoutCount = 1,
                                              .pSetLayouts = &set_layout,
                                              .pushConstantRangeCount = spec.push_bytes ? 1u : 0u,
                                              .pPushConstantRanges = &range});
    vk::raii::ShaderModule module(
        device_, vk::ShaderModuleCreateInfo{.codeSize = spirv->size() * sizeof(std::uint32_t),
                                            .pCode = spirv->data()});
    // Every constant the host knows, 4 bytes each; ids the shader lacks are ignored by Vulkan.
    std::vector<vk::SpecializationMapEntry> entries;
    std::vector<std::int32_t> values;
    for (const auto& [id, value] : constants) {
      entries.push_back({.constantID = id,
                         .offset = std::uint32_t(values.size() * sizeof(std::int32_t)),
                         .size = sizeof(std::int32_t)});
      values.push_back(value);
    }
    vk::SpecializationInfo specialization{.mapEntryCount = std::uint32_t(entries.size()),
                                          .pMapEntries = entries.data(),
                                          .dataSize = values.size() * sizeof(std::int32_t),
                                          .pData = values.data()};
    vk::ComputePipelineCreateInfo info{.stage = {.stage = vk::ShaderStageFlagBits::eCompute,
                                                 .module = *module,
                                                 .pName = "main",
                                                 .pSpecializationInfo = &specialization},
                                       .layout = *k->layout};
    k->pipeline = vk::raii::Pipeline(device_, pipeline_cache_, info);
  } catch (const std::exception& e) {
    return vulkan_error("creating the pipeline " + key, e);
  }
  return k;
}

// The file's data seeds the cache only if its header is this device's: Vulkan requires drivers
// to check it too, but a short file must not reach one that trusts the length it reads.
void Device::open_pipeline_cache(const vk::PhysicalDeviceProperties& props) {
  static_assert(VK_UUID_SIZE == 16 && VK_PIPELINE_CACHE_HEADER_VERSION_ONE == 1);
  PipelineCacheIdentity id{props.vendorID, props.deviceID, {}};
  std::memcpy(id.uuid.data(), props.pipelineCacheUUID.data(), id.uuid.size());
  std::vector<std::uint8_t> data;
  if (!cache_dir_.empty()) {
    pipeline_cache_path_ = cache_dir_ + "/" + pipeline_cache_file_name(id);
    if (auto file = read_cache_file(pipeline_cache_path_, kMaxPipelineCacheBytes))
      if (pipeline_cache_header_matches(*file, id)) data = std::move(*file);
  }
  try {
    pipeline_cache_ = vk::raii::PipelineCache(
        device_, vk::PipelineCacheCreateInfo{.initialDataSize = data.size(),
                                             .pInitialData = data.empty() ? nullptr : data.data()});
    pipeline_cache_loaded_ = data.size();
  } catch (const std::exception&) {
    // The driver refused the data after all: start empty (the file is rewritten on save).
    pipeline_cache_ = vk::raii::PipelineCache(device_, vk::PipelineCacheCreateInfo{});
    pipeline_cache_loaded_ = 0;
  }
}

// Best effort: a cache that cannot be written costs compiles at the next start, not a render.
void Device::save_pipeline_cache() {
  if (pipeline_cache_path_.empty()) return;
  try {
    const std::vector<std::uint8_t> data = pipeline_cache_.getData();
    if (data.size() <= kMaxPipelineCacheBytes)
      (void)write_cache_file(pipeline_cache_path_, data.data(), data.size());
  } catch (const std::exception&) {
  }
}

std::vector<std::string> Device::cache_read_dirs() const {
  std::vector<std::string> dirs;
  for (const std::string* dir : {&cache_dir_, &seed_dir_})
    if (!dir->empty()) dirs.push_back(*dir);
  return dirs;
}

std::size_t Device::compiled_kernels() const {
  std::lock_guard<std::mutex> lock(kernels_mutex_);
  return kernels_.size();
}

Device::Compiles Device::compiles() const {
  std::lock_guard<std::mutex> lock(kernels_mutex_);
  return {kernels_.size(), compile_ms_};
}

api::Status Device::run(const std::vector<Dispatch>& dispatches) {
  if (dispatches.empty()) return api::ok_status();
  for (const Dispatch& d : dispatches)
    if (auto st = check_bindings(d); !st) return st;
  std::lock_guard<std::mutex> lock(queue_mutex_);
  try {
    std::uint32_t storage_total = 0, texel_total = 0, uniform_total = 0;
    for (const auto& d : dispatches) {
      texel_total += std::uint32_t(d.kernel->texel_buffers.size());
      uniform_total += std::uint32_t(d.kernel->uniform_buffers.size());
      storage_total += std::uint32_t(d.kernel->buffers.size() - d.kernel->texel_buffers.size() -
                                     d.kernel->uniform_buffers.size());
    }
    const vk::DescriptorPoolSize pool_sizes[3] = {{.type = vk::DescriptorType::eStorageBuffer,
                                                   .descriptorCount = std::max(storage_total, 1u)},
                                                  {.type = vk::DescriptorType::eUniformTexelBuffer,
                                                   .descriptorCount = std::max(texel_total, 1u)},
                                                  {.type = vk::DescriptorType::eUniformBuffer,
                                                   .descriptorCount = std::max(uniform_total, 1u)}};
    vk::raii::DescriptorPool pool(
        device_,
        vk::DescriptorPoolCreateInfo{.flags = vk::DescriptorPoolCreateFlagBits::eFreeDescriptorSet,
                                     .maxSets = static_cast<std::uint32_t>(dispatches.size()),
                                     .poolSizeCount = 3,
                                     .pPoolSizes = pool_sizes});
    std::vector<vk::raii::BufferView> views;  // the texel buffers' views, alive until the fence
    views.reserve(texel_total);

    std::vector<vk::raii::DescriptorSet> sets;
    for (const auto& d : dispatches) {
      vk::DescriptorSetLayout layout = *d.kernel->set_layout;
      vk::raii::DescriptorSets allocated(
          device_, vk::DescriptorSetAllocateInfo{
                       .descriptorPool = *pool, .descriptorSetCount = 1, .pSetLayouts = &layout});
      sets.push_back(std::move(allocated[0]));
      std::vector<vk::DescriptorBufferInfo> infos(d.buffers.size());
      std::vector<vk::BufferView> view_handles(d.buffers.size());
      std::vector<vk::WriteDescriptorSet> writes;
      for (std::size_t i = 0; i < d.buffers.size(); ++i) {
        const BufferBinding& b = d.buffers[i];
        vk::WriteDescriptorSet w{
            .dstSet = *sets.back(),
            .dstBinding = std::uint32_t(b.binding),
            .descriptorCount = 1,
            .descriptorType = d.kernel->descriptor_type(std::uint32_t(b.binding))};
        if (w.descriptorType == vk::DescriptorType::eUniformTexelBuffer) {
          views.emplace_back(device_,
                             vk::BufferViewCreateInfo{.buffer = b.buffer->handle(),
                                                      .format = vk::Format::eR32G32B32A32Sfloat,
                                                      .offset = 0,
                                                      .range = b.buffer->size() / 16 * 16});
          view_handles[i] = *views.back();
          w.pTexelBufferView = &view_handles[i];
        } else {
          infos[i] = vk::DescriptorBufferInfo{
              .buffer = b.buffer->handle(), .offset = 0, .range = b.buffer->size()};
          w.pBufferInfo = &infos[i];
        }
        writes.push_back(w);
      }
      device_.updateDescriptorSets(writes, nullptr);
    }

    vk::raii::CommandBuffers cbs(
        device_, vk::CommandBufferAllocateInfo{.commandPool = *command_pool_,
                                               .level = vk::CommandBufferLevel::ePrimary,
                                               .commandBufferCount = 1});
    vk::raii::CommandBuffer& cb = cbs[0];
    cb.begin(vk::CommandBufferBeginInfo{.flags = vk::CommandBufferUsageFlagBits::eOneTimeSubmit});
    for (std::size_t i = 0; i < dispatches.size(); ++i) {
      const Dispatch& d = dispatches[i];
      if (i > 0) {
        // The previous kernel's writes (a level, the linear image) are this kernel's reads.
        vk::MemoryBarrier barrier{
            .srcAccessMask = vk::AccessFlagBits::eShaderWrite,
            .dstAccessMask = vk::AccessFlagBits::eShaderRead | vk::AccessFlagBits::eShaderWrite};
        cb.pipelineBarrier(vk::PipelineStageFlagBits::eComputeShader,
                           vk::PipelineStageFlagBits::eComputeShader, {}, barrier, nullptr,
                           nullptr);
      }
      cb.bindPipeline(vk::PipelineBindPoint::eCompute, *d.kernel->pipeline);
      cb.bindDescriptorSets(vk::PipelineBindPoint::eCompute, *d.kernel->layout, 0, *sets[i],
                            nullptr);
      if (!d.push.empty())
        cb.pushConstants<std::uint8_t>(*d.kernel->layout, vk::ShaderStageFlagBits::eCompute, 0,
                                       d.push);
      cb.dispatch(d.groups_x, d.groups_y, d.groups_z);
    }
    // Make the shader writes visible to the host reading the mapped buffers after the fence.
    vk::MemoryBarrier to_host{.srcAccessMask = vk::AccessFlagBits::eShaderWrite,
                              .dstAccessMask = vk::AccessFlagBits::eHostRead};
    cb.pipelineBarrier(vk::PipelineStageFlagBits::eComputeShader, vk::PipelineStageFlagBits::eHost,
                       {}, to_host, nullptr, nullptr);
    cb.end();

    vk::raii::Fence fence(device_, vk::FenceCreateInfo{});
    vk::CommandBuffer raw = *cb;
    queue_.submit(vk::SubmitInfo{.commandBufferCount = 1, .pCommandBuffers = &raw}, *fence);
    // Dispatches are bounded by validated inputs (size, samples, swatch count), so this wait
    // ends; lavapipe cannot cancel a dispatch anyway (docs/threats.md, T13).
    const auto result = device_.waitForFences(*fence, VK_TRUE, UINT64_MAX);
    if (result != vk::Result::eSuccess)
      return api::make_error(api::ErrorCode::RenderFailed,
                             "waiting for the render fence failed: " + vk::to_string(result));
  } catch (const std::exception& e) {
    return vulkan_error("running " + std::to_string(dispatches.size()) + " dispatches", e);
  }
  return api::ok_status();
}

}  // namespace swatchd::compute
