// The render worker process (`swatchd worker --fd N`): it owns one renderer (one Vulkan device,
// its pipelines and caches, kept warm across requests) and answers the Render frames the worker
// pool (server/worker_pool.hpp) sends over the socket N, one at a time, until the socket closes.
#pragma once

#include <functional>
#include <memory>

#include "api/error.hpp"
#include "compute/renderer.hpp"

namespace swatchd::server {

// Says Hello with the renderer's device, then serves Render frames until the pool closes the
// socket (returns 0) or sends something that is not a frame of ours (returns 3).
int run_worker(compute::Renderer& renderer, int fd);

// Says Hello with the error that kept the worker from having a renderer; returns 3.
int report_worker_failure(const api::ApiError& error, int fd);

// Compiles the variant most first requests need: one swatch of the default material with
// display pixels only, as a PNG preview asks for it. One swatch is a chunk under
// compute/split_sum.cpp's kClassesFrom, so this compiles the Edge pipeline that single-swatch
// requests use; a first batch of 8 or more of one variant still compiles its Outside and Inside
// pipelines. The pipeline does not depend on the size; kFirstVariantSize keeps the warm-up's
// environment table small (a 256 x 256 one takes about 0.1 s, which a first request at the
// default size pays; warming at 256 moved it into start-up: ready 0.1-0.2 s later, not kept).
// The worker runs it before it says Hello (ready): run beside a first request, it held up that
// request's dispatches in the device's one queue. The image is dropped, and an error is left to
// the request that needs the variant. `swatchd seed` runs it to keep its SPIR-V.
inline constexpr int kFirstVariantSize = 64;
api::Status render_first_variant(compute::Renderer& renderer);

using RendererFactory = std::function<api::Expected<std::unique_ptr<compute::Renderer>>()>;

// The whole worker command: `argv[0] worker --fd N`. Closes every other descriptor, dies with
// the process that started it, makes the renderer with `factory` and runs it.
int worker_main(int argc, char** argv, const RendererFactory& factory);

}  // namespace swatchd::server
