#include "tests/fuzz/fuzz_resources.hpp"

#include "tests/support/gltf_fixtures.hpp"

namespace swatchd::fuzz {

const std::map<std::string, std::string>& upload_resources() {
  static const std::map<std::string, std::string> resources = {
      {"textures/a.png", test::make_png(2, 2, 10, 200, 30, 255)},
      {"textures/b.jpg", test::fake_jpeg()},
      {"buffer.bin", std::string(64, '\0')},
      {"notes.txt", "not an image"},
  };
  return resources;
}

}  // namespace swatchd::fuzz
