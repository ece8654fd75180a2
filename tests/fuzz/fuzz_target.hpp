// What every fuzz target in tests/fuzz/ defines: libFuzzer's entry point. Each *_fuzz.cpp is
// built twice: with -fsanitize=fuzzer as fuzz_<target> (SWATCHD_FUZZ=ON, clang, its own build
// directory; tests/fuzz/run.sh) and with replay_main.cpp as fuzz_replay_<target>, a plain
// program ctest runs over tests/fuzz/corpus/<target>/ and tests/fuzz/regressions/<target>/.
// docs/fuzzing.md says what each target covers and what the runs found.
//
// Besides crashes, hangs and sanitizer reports, every target checks one oracle: bad bytes are the
// client's fault, so no entry point may answer them with ErrorCode::Internal (a 500).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "api/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace swatchd::fuzz {

inline std::string bytes(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// Aborts (a finding) when `error` is an internal error, printing its detail.
inline void expect_not_internal(const api::ApiError& error, const char* where) {
  if (error.code != api::ErrorCode::Internal) return;
  std::fprintf(stderr, "fuzz oracle: %s answered bad input with Internal (500): %s\n", where,
               error.detail.c_str());
  __builtin_trap();
}

}  // namespace swatchd::fuzz
