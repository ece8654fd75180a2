// The seam between the routes and whatever runs renders. The routes hand over a parsed request
// and get the response or an error (503 busy when there is no room); they know nothing of
// slots, queues or threads. Two runners: server/render_gate (a bounded gate in front of an
// in-process renderer) and, in `serve`, server/render_stack (the scheduler and worker pool).
#pragma once

#include <cstdint>

#include "api/error.hpp"
#include "server/swatch_service.hpp"

namespace swatchd::server {

struct RenderLoad {
  int active = 0, waiting = 0;              // renders running / queued right now
  std::uint64_t worker_resident_bytes = 0;  // worker processes' resident memory (0: none)
};

class RenderRunner {
 public:
  virtual ~RenderRunner() = default;
  // The response, the service's own error, or Busy when the request found no room.
  virtual api::Expected<SwatchResponse> run(const SwatchRequest& request) = 0;
  // The same, telling `progress` as the swatches are rendered (an async job's status); a runner
  // that cannot tell runs it plainly.
  virtual api::Expected<SwatchResponse> run_with_progress(const SwatchRequest& request,
                                                          const RenderProgress& /*progress*/) {
    return run(request);
  }
  virtual RenderLoad load() const = 0;
  // /readyz asks this too: false while no renderer can take work (no worker is up yet).
  virtual bool ready() const { return true; }
  // Retry-After of a 503 that has no figure of its own (stopping): seconds; 0 = the default.
  virtual int retry_after_s() const { return 0; }
};

}  // namespace swatchd::server
