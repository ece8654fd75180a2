#include "compute/environment_table.hpp"

#include "compute/gpu_types.hpp"

namespace swatchd::compute {
namespace {

constexpr Workgroup kTableWorkgroup{8, 8};

struct TablePush {
  std::int32_t size, pad0, pad1, pad2;
  std::array<float, 4> env_frame;
};

int level_count(const PrefilteredEnvironment& env) {
  return env.layout->as<GpuEnvLayout>()->counts[0];
}

bool same_owner(const std::weak_ptr<const PrefilteredEnvironment>& a,
                const std::shared_ptr<const PrefilteredEnvironment>& b) {
  return !a.owner_before(b) && !b.owner_before(a);
}

}  // namespace

std::size_t EnvironmentTables::table_bytes(int size, int levels) {
  return std::size_t(size) * std::size_t(size) * std::size_t(levels + 1) * 16;
}

api::Expected<std::shared_ptr<const Buffer>> EnvironmentTables::get(
    const std::shared_ptr<const PrefilteredEnvironment>& env, int size,
    const std::array<float, 4>& frame) {
  if (table_bytes(size, level_count(*env)) > kMaxBytes / 2) return std::shared_ptr<const Buffer>();
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto it = entries_.begin(); it != entries_.end();) {
    if (it->env.expired()) {  // its environment left the environment cache
      bytes_ -= it->table->size();
      it = entries_.erase(it);
      continue;
    }
    if (same_owner(it->env, env) && it->size == size && it->frame == frame) {
      entries_.splice(entries_.begin(), entries_, it);
      return entries_.front().table;
    }
    ++it;
  }
  auto table = build(*env, size, frame);
  if (!table) return table.error();
  entries_.push_front({env, size, frame, *table});
  bytes_ += (*table)->size();
  while (bytes_ > kMaxBytes) {
    bytes_ -= entries_.back().table->size();
    entries_.pop_back();
  }
  return entries_.front().table;
}

api::Expected<std::shared_ptr<const Buffer>> EnvironmentTables::build(
    const PrefilteredEnvironment& env, int size, const std::array<float, 4>& frame) {
  auto buffer = device_.create_buffer(table_bytes(size, level_count(env)));
  if (!buffer) return buffer.error();
  auto kernel = device_.kernel("env_table.comp", {}, {kTableWorkgroup, sizeof(TablePush), {}});
  if (!kernel) return kernel.error();
  TablePush push{size, 0, 0, 0, frame};
  const std::uint32_t groups_x = groups_for(std::uint32_t(size), kTableWorkgroup.x);
  const std::uint32_t groups_y = groups_for(std::uint32_t(size), kTableWorkgroup.y);
  auto status = device_.run({{*kernel,
                              {{Binding::EnvTexels, env.texels.get()},
                               {Binding::EnvLayout, env.layout.get()},
                               {Binding::EnvTable, buffer->get()}},
                              push_bytes(push),
                              groups_x,
                              groups_y,
                              1}});
  if (!status) return status.error();
  return std::shared_ptr<const Buffer>(std::move(*buffer));
}

}  // namespace swatchd::compute
