// The command line of `swatchd serve` and `swatchd render`: flags and SWATCHD_* environment
// variables in, a validated configuration out (or the exit code and text to end with). No I/O
// beyond the lookup of environment variables, which tests may replace.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "api/error.hpp"
#include "api/options.hpp"
#include "compute/renderer.hpp"
#include "server/auth.hpp"
#include "server/environment_files.hpp"
#include "server/http_server.hpp"
#include "server/render_stack.hpp"
#include "server/swatch_service.hpp"

namespace swatchd::cli {

// Reads an environment variable (nullptr when unset); std::getenv by default.
using EnvLookup = std::function<const char*(const char*)>;
EnvLookup process_environment();

// How a command ends without running: --help (code 0, text on stdout) or a bad flag or variable
// (code 2, text on stderr).
struct Exit {
  int code = 0;
  std::string out, err;
};

struct ServeConfig {
  server::ServiceConfig service;
  server::HttpConfig http;
  server::AuthConfig auth;
  compute::RendererConfig renderer{{}, server::load_environment_file};
  server::RenderStackConfig stack;               // worker processes and the scheduler
  std::chrono::milliseconds drain_grace{30000};  // SIGTERM: renders in flight get this long
};

struct RenderConfig {
  server::ServiceConfig service;
  compute::RendererConfig renderer{{}, server::load_environment_file};
  std::vector<std::string> files;
  api::Params params;  // the request options, as the query string would carry them
  std::filesystem::path out_dir = ".";
  std::optional<std::string> env_file;  // --env-file: an .hdr/.exr to light with
  bool sheet = false;                   // --sheet: one sheet per file instead of one per swatch
  int jobs = 2;                         // --jobs: files in flight (their swatches share batches)
  bool progress_bar = true;             // --no-progress false: plain lines even on a terminal
};

// A setting of `swatchd serve` that is not a limit (those are api::kLimitTable): its flag
// (--<flag>; empty = a variable only), its variable, and how a value is applied. The defaults are
// ServeConfig's own; `show` prints one, `unset` says what an empty one means.
struct ServeSetting {
  std::string_view flag, env, value_name, help;
  bool (*apply)(ServeConfig&, const std::string&);  // false: the value is not valid
  std::string (*show)(const ServeConfig&);
  std::string_view unset = "";
};
const std::vector<ServeSetting>& serve_settings();

// A flag of `swatchd render` that is neither a request option (api::kOptionTable) nor a limit.
struct RenderFlag {
  std::string_view flag, value_name, help;  // value_name "": a switch (applied with "true")
  bool (*apply)(RenderConfig&, const std::string&);  // false: the value is not valid
};
const std::vector<RenderFlag>& render_flags();

// args are the command's own arguments (argv[2..]); variables and flags override `defaults`.
std::variant<ServeConfig, Exit> parse_serve(const std::vector<std::string>& args,
                                            const EnvLookup& env = process_environment(),
                                            ServeConfig defaults = {});
std::variant<RenderConfig, Exit> parse_render(const std::vector<std::string>& args,
                                              const EnvLookup& env = process_environment());

// The renderer's settings from SWATCHD_VK_DEVICE (all three commands that render read it).
compute::RendererConfig renderer_from_environment(const EnvLookup& env = process_environment());

// "swatchd: error <code>: <detail> (at <pointer>)".
void print_error(std::ostream& out, const api::ApiError& e);

}  // namespace swatchd::cli
