// The inputs of `swatchd render`: file and folder arguments expanded into the glTF files to
// render (a folder: its .glb and .gltf files, recursively, in path order), each with the unique,
// file-system-safe stem its outputs are named after.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace swatchd::cli {

struct RenderInput {
  std::filesystem::path path;
  std::string stem;   // "chair", or "sub_chair" for sub/chair.glb under a folder argument
  std::string error;  // not empty: the argument names nothing readable (the file is not rendered)
};

std::vector<RenderInput> expand_inputs(const std::vector<std::string>& arguments);

}  // namespace swatchd::cli
