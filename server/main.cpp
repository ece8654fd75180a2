// swatchd: the HTTP service (`swatchd serve`) and the same renderer without HTTP
// (`swatchd render`), both front doors onto server::SwatchService. This file only dispatches:
// the flags are read in server/cli_config, each command runs in server/cli_<command>.
#include <iostream>
#include <string>
#include <variant>
#include <vector>

#include "server/cli_config.hpp"
#include "server/cli_doc_tables.hpp"
#include "server/cli_health.hpp"
#include "server/cli_help.hpp"
#include "server/cli_render.hpp"
#include "server/cli_seed.hpp"
#include "server/cli_serve.hpp"
#include "server/container_limits.hpp"
#include "server/worker_main.hpp"

namespace {

using namespace swatchd;

// Parses the command's arguments with `parse`, then runs it with `run` (or ends as told).
template <class Parse, class Run>
int dispatch(int argc, char** argv, Parse parse, Run run) {
  const std::vector<std::string> args(argv + 2, argv + argc);
  auto parsed = parse(args, cli::process_environment());
  if (auto* exit = std::get_if<cli::Exit>(&parsed)) {
    std::cout << exit->out;
    std::cerr << exit->err;
    return exit->code;
  }
  return run(std::get<0>(parsed));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << cli::usage();
    return 2;
  }
  const std::string cmd = argv[1];
  if (cmd == "serve") {
    cli::ServeConfig defaults;
    defaults.stack.cpus = server::apply_cpu_quota(defaults.http);  // workers, queue sizes
    defaults.stack.container_memory_bytes = server::apply_memory_limit().bytes.value_or(0);
    const auto parse = [&](const std::vector<std::string>& args, const cli::EnvLookup& env) {
      return cli::parse_serve(args, env, defaults);  // variables and flags override the quota
    };
    return dispatch(argc, argv, parse, cli::run_serve);
  }
  if (cmd == "render") return dispatch(argc, argv, cli::parse_render, cli::run_render);
  if (cmd == "health") return server::run_health(argc, argv);
  if (cmd == "worker") {  // the worker pool starts it
    const auto make_renderer = [] {
      return compute::create_vulkan_renderer(cli::renderer_from_environment());
    };
    return server::worker_main(argc, argv, make_renderer);
  }
  if (cmd == "seed") return cli::run_seed(argc, argv);
  if (cmd == "doc-tables") return cli::run_doc_tables({argv + 2, argv + argc});
  if (cmd == "--help" || cmd == "-h" || cmd == "help") {
    std::cout << cli::usage();
    return 0;
  }
  std::cerr << "swatchd: unknown command '" << cmd << "'\n" << cli::usage();
  return 2;
}
