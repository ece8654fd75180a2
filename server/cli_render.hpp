// `swatchd render`: the HTTP service's pipeline (server::SwatchService) without HTTP, for CI.
// Files and folders in; `--jobs` files in flight, their swatches merged into shared batches by
// the scheduler; one image per swatch (or a sheet per file) and manifest.json out.
#pragma once

#include "server/cli_config.hpp"

namespace swatchd::cli {

// Exit code: 0 all rendered; 1 warnings under --strict; 2 some input was bad (the rest rendered
// and listed); 3 a render or a write failed.
int run_render(const RenderConfig& config);

}  // namespace swatchd::cli
