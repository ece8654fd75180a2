// `swatchd render`: the HTTP service's pipeline (server::SwatchService) without HTTP. Each file
// becomes one image per material x IOR plus the sheet, written into the output folder.
#pragma once

#include "server/cli_config.hpp"

namespace swatchd::cli {

// Exit code: 0 when every file rendered and was written, 1 otherwise.
int run_render(const RenderConfig& config);

}  // namespace swatchd::cli
