// What every fuzz target in tests/fuzz/ defines: libFuzzer's entry point. Each *_fuzz.cpp is
// built twice: with -fsanitize=fuzzer as fuzz_<target> (SWATCHD_FUZZ=ON, clang, its own build
// directory; tests/fuzz/run.sh) and with replay_main.cpp as fuzz_replay_<target>, a plain
// program ctest runs over tests/fuzz/corpus/<target>/ and tests/fuzz/regressions/<target>/.
// docs/fuzzing.md says what each target covers and what the runs found.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace swatchd::fuzz {

inline std::string bytes(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

}  // namespace swatchd::fuzz
