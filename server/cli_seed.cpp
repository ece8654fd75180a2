#include "server/cli_seed.hpp"

#include <cstdio>
#include <filesystem>
#include <string>

#include "server/cli_config.hpp"
#include "server/worker_main.hpp"

namespace swatchd::cli {

int run_seed(int argc, char** argv) {
  const std::string arg = argc == 3 ? argv[2] : "";
  if (arg.empty() || arg == "--help" || arg == "-h") {
    std::fprintf(
        arg.empty() ? stderr : stdout,
        "usage: swatchd seed DIR\n"
        "Writes into DIR what a render worker computes before it is ready (the GGX table,\n"
        "the default environment prefiltered) and its first variant's SPIR-V, for\n"
        "SWATCHD_SEED_DIR. The build makes <build>/swatchd-seed this way.\n");
    return arg.empty() ? 2 : 0;
  }
  compute::RendererConfig config = renderer_from_environment(process_environment());
  config.cache_dir = arg;
  config.seed_dir.clear();  // computed here, not read from an older seed
  std::error_code ec;
  std::filesystem::create_directories(arg, ec);
  auto renderer = compute::create_vulkan_renderer(config);
  if (!renderer) {
    std::fprintf(stderr, "swatchd seed: %s\n", renderer.error().detail.c_str());
    return 3;
  }
  if (auto st = server::render_first_variant(**renderer); !st) {
    std::fprintf(stderr, "swatchd seed: %s\n", st.error().detail.c_str());
    return 3;
  }
  std::uintmax_t files = 0, bytes = 0;
  for (const auto& entry : std::filesystem::directory_iterator(arg, ec))
    if (entry.is_regular_file(ec)) ++files, bytes += entry.file_size(ec);
  std::printf("swatchd seed: %s: %ju files, %ju bytes\n", arg.c_str(), files, bytes);
  return 0;
}

}  // namespace swatchd::cli
