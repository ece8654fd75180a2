// The multipart resources the gltf_json and glb targets hand to api::load_gltf with every input:
// the names the generated seeds (make_corpus.cpp) use as relative uris, so mutations of a seed
// still resolve to real bytes. Made by the test fixtures (tests/support/gltf_fixtures).
#pragma once

#include <map>
#include <string>

namespace swatchd::fuzz {

// "textures/a.png" (a valid 2x2 PNG), "textures/b.jpg" (JPEG magic only), "buffer.bin" (64 zero
// bytes), "notes.txt" (text, not an image).
const std::map<std::string, std::string>& upload_resources();

}  // namespace swatchd::fuzz
