// The paths of build_paths.hpp, from definitions that tests/CMakeLists.txt sets on this file only.
#include "tests/support/build_paths.hpp"

namespace swatchd::test {

const char* source_dir() {
  return SWATCHD_SOURCE_DIR;
}
const char* swatchd_binary() {
  return SWATCHD_BINARY;
}
const char* fake_worker_binary() {
  return SWATCHD_FAKE_WORKER;
}

}  // namespace swatchd::test
