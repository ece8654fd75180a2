// `swatchd seed DIR`: fills DIR with what a worker computes before it says it is ready (the GGX
// table, the default environment prefiltered) and the SPIR-V of the variant it compiles first,
// as the cache folder would keep them. The build runs it into <build>/swatchd-seed and installs
// that as share/swatchd/seed, which workers read when their cache folder lacks a file
// (compute/pipeline_cache.hpp), so a first start on a fresh machine or container starts as fast
// as a restart.
#pragma once

namespace swatchd::cli {

// argv[1] is "seed". Exit 0 when DIR was filled, 2 for a usage error, 3 when the renderer failed.
int run_seed(int argc, char** argv);

}  // namespace swatchd::cli
