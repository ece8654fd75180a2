#include "compute/fault_injection.hpp"

#include <atomic>
#include <cstdlib>
#include <sstream>
#include <string>

namespace swatchd::compute {
namespace {

std::atomic<bool> g_armed{false};

const char* fault_name(Fault f) {
  switch (f) {
    case Fault::Device:
      return "device";
    case Fault::Alloc:
      return "alloc";
    case Fault::Shader:
      return "shader";
    case Fault::Slow:
      return "slow";
  }
  return "";
}

bool named_in_environment(Fault f) {
  const char* v = std::getenv("SWATCHD_FAULT");
  if (!v) return false;
  std::istringstream list(v);
  for (std::string item; std::getline(list, item, ',');)
    if (item == fault_name(f)) return true;
  return false;
}

}  // namespace

bool fault_active(Fault fault) {
  if (!named_in_environment(fault)) return false;
  return fault == Fault::Device || g_armed.load();
}

std::optional<api::ApiError> injected_fault(Fault fault) {
  if (!fault_active(fault)) return std::nullopt;
  const std::string what = fault == Fault::Device  ? "creating the Vulkan device"
                           : fault == Fault::Alloc ? "allocating a buffer"
                                                   : "compiling a shader";
  return api::make_error(
      fault == Fault::Device ? api::ErrorCode::NotReady : api::ErrorCode::RenderFailed,
      what + " failed: fault injected by SWATCHD_FAULT=" + fault_name(fault));
}

void arm_render_faults() {
  g_armed = true;
}

}  // namespace swatchd::compute
