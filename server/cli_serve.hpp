// `swatchd serve`: the HTTP service until SIGINT or SIGTERM, which stop it gracefully.
#pragma once

#include "server/cli_config.hpp"

namespace swatchd::cli {

// Exit code: 0 after a clean stop, 1 when the renderer or the listener could not start.
int run_serve(const ServeConfig& config);

}  // namespace swatchd::cli
