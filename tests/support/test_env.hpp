// Where tests find the read-only third-party assets (../shared), and small file helpers.
#pragma once

#include <optional>
#include <string>

#include "api/gltf_upload.hpp"

namespace swatchd::test {

// $SWATCHD_SHARED_DIR (set by tests/CMakeLists.txt to ../shared) if it exists, else nullopt.
// Tests that need it: if (!shared_dir()) GTEST_SKIP() << kNoSharedDir;
std::optional<std::string> shared_dir();
inline constexpr const char* kNoSharedDir =
    "../shared is absent (SWATCHD_SHARED_DIR unset or missing): the third-party assets this "
    "test reads are not available on this machine";

std::string read_file(const std::string& path);

// The upload a client would send for a sample asset file: the .glb / .gltf as the document, every
// other file of its folder (recursively, except other .gltf/.glb) as a multipart part named by
// its relative path (the relative uri a .gltf uses).
api::Upload sample_asset_upload(const std::string& file);

}  // namespace swatchd::test
