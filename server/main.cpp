// swatchd: the HTTP service (`swatchd serve`) and the same renderer without HTTP
// (`swatchd render`), both front doors onto server::SwatchService.
#include <pthread.h>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "compute/renderer.hpp"
#include "server/cli_health.hpp"
#include "server/cpu_quota.hpp"
#include "server/http_server.hpp"
#include "server/problem.hpp"
#include "server/swatch_service.hpp"
#include "server/worker_main.hpp"

namespace fs = std::filesystem;
using namespace swatchd;

namespace {

// One row per configurable limit: flag --<flag>, environment variable SWATCHD_<ENV>.
struct LimitFlag {
  const char* flag;
  const char* env;
  const char* help;
  std::function<void(api::Limits&, unsigned long long)> set;
  std::function<unsigned long long(const api::Limits&)> get;
};

const std::vector<LimitFlag>& limit_flags() {
#define SWATCHD_LIMIT(flag, env, field, help)                                                      \
  LimitFlag {                                                                                      \
    flag, env, help, [](api::Limits& l, unsigned long long v) { l.field = decltype(l.field)(v); }, \
        [](const api::Limits& l) { return (unsigned long long)l.field; }                           \
  }
  static const std::vector<LimitFlag> flags = {
      SWATCHD_LIMIT("max-body-bytes", "SWATCHD_MAX_BODY_BYTES", max_body_bytes,
                    "request body size"),
      SWATCHD_LIMIT("max-json-depth", "SWATCHD_MAX_JSON_DEPTH", max_json_depth,
                    "glTF JSON nesting depth"),
      SWATCHD_LIMIT("max-image-pixels", "SWATCHD_MAX_IMAGE_PIXELS", max_image_pixels,
                    "pixels of one decoded texture"),
      SWATCHD_LIMIT("max-total-pixels", "SWATCHD_MAX_TOTAL_PIXELS", max_total_pixels,
                    "decoded texture pixels per request"),
      SWATCHD_LIMIT("max-materials", "SWATCHD_MAX_MATERIALS", max_materials,
                    "materials in one upload"),
      SWATCHD_LIMIT("max-ior-values", "SWATCHD_MAX_IOR_VALUES", max_ior_values, "entries of ior="),
      SWATCHD_LIMIT("max-swatches", "SWATCHD_MAX_SWATCHES", max_swatches,
                    "materials x IORs per request"),
      SWATCHD_LIMIT("max-output-pixels", "SWATCHD_MAX_OUTPUT_PIXELS", max_output_pixels,
                    "swatches x size^2 per request"),
      SWATCHD_LIMIT("max-parts", "SWATCHD_MAX_PARTS", max_multipart_parts,
                    "parts of a multipart upload"),
      SWATCHD_LIMIT("max-environment-bytes", "SWATCHD_MAX_ENVIRONMENT_BYTES", max_environment_bytes,
                    "an uploaded .hdr/.exr"),
      SWATCHD_LIMIT("max-environment-side", "SWATCHD_MAX_ENVIRONMENT_SIDE", max_environment_side,
                    "environment width/height"),
  };
#undef SWATCHD_LIMIT
  return flags;
}

bool parse_count(const std::string& text, unsigned long long& out) {
  if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos) return false;
  try {
    out = std::stoull(text);
  } catch (...) {
    return false;
  }
  return true;
}

// Limits from SWATCHD_* environment variables; flags override them later.
bool limits_from_environment(api::Limits& limits) {
  for (const auto& f : limit_flags()) {
    if (const char* v = std::getenv(f.env)) {
      unsigned long long n;
      if (!parse_count(v, n)) {
        std::cerr << "swatchd: " << f.env << "=" << v << " is not a whole number\n";
        return false;
      }
      f.set(limits, n);
    }
  }
  return true;
}

std::string limits_help() {
  std::ostringstream ss;
  const api::Limits defaults;
  for (const auto& f : limit_flags())
    ss << "  --" << f.flag << " N  (" << f.env << ", default " << f.get(defaults) << "): " << f.help
       << "\n";
  return ss.str();
}

const char* kUsage =
    "usage: swatchd serve [options]      run the HTTP service\n"
    "       swatchd render FILE... [options]  render swatches to files, no HTTP\n"
    "       swatchd health [--port P]       exit 0 when GET /readyz answers 200\n"
    "       swatchd COMMAND --help\n";

std::string serve_help() {
  return std::string("usage: swatchd serve [--host H] [--port P] [--env-dir DIR] [limits]\n") +
         "  --host H        address to listen on (SWATCHD_HOST, default 127.0.0.1)\n"
         "  --port P        port (SWATCHD_PORT, default 8080)\n"
         "  --env-dir DIR   directory of .hdr/.exr maps selectable as environment=<file stem>\n"
         "                  (SWATCHD_ENV_DIR)\n"
         "  --max-concurrent N  renders at once (default 1); --max-queued N  waiting renders\n"
         "                  before 503 busy (default 8)\n"
         "Vulkan device: SWATCHD_VK_DEVICE=<name substring>, else the first with a compute queue.\n"
         "Limits:\n" +
         limits_help();
}

std::string render_help() {
  return std::string(
             "usage: swatchd render FILE.glb|FILE.gltf... [options]\n"
             "Writes one image per material x IOR plus the sheet, named\n"
             "<file>_m<material>_ior<value>.<fmt> and <file>_sheet.<fmt>, into --out.\n"
             "  --ior LIST          numbers (0 or >= 1) or 'material' (default material)\n"
             "  --material LIST     indices or names (default all)\n"
             "  --size N            16..2048 (default 256)\n"
             "  --format png|exr    (default png)\n"
             "  --environment NAME  studio (default), white, sky, or a stem in --env-dir\n"
             "  --env-file F        an equirectangular .hdr/.exr to light with\n"
             "  --env-dir DIR       as for serve\n"
             "  --background B      checker (default), pattern, environment, transparent, #rrggbb\n"
             "  --tonemap T         pbr-neutral (default), aces, none\n"
             "  --model M           physical (default), gltf\n"
             "  --quality Q         draft, preview (default), final, reference; knobs override:\n"
             "                      --integrator split-sum|monte-carlo --samples N --aa N\n"
             "                      --env_width N --prefilter_samples N --specular_levels N\n"
             "                      --precision fp32|fp64 --seed N --bounces N\n"
             "                      --transmission_samples N (see GET /v1/info)\n"
             "  --strict            fail on any warning\n"
             "  --out DIR           output directory (default .)\n"
             "Limits:\n") +
         limits_help();
}

std::string percent_decode(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && std::isxdigit((unsigned char)s[i + 1]) &&
        std::isxdigit((unsigned char)s[i + 2])) {
      out += char(std::stoi(s.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

bool read_file(const fs::path& p, std::string& out) {
  std::ifstream in(p, std::ios::binary);
  if (!in) return false;
  std::ostringstream ss;
  ss << in.rdbuf();
  out = ss.str();
  return true;
}

// The upload the CLI builds from a local file: a .gltf brings the files its uris name from its
// own folder (the loader still rejects any uri that would leave it).
api::Upload upload_from_file(const fs::path& path, const std::string& bytes) {
  api::Upload up;
  up.kind = api::sniff_upload_kind(bytes);
  up.document = bytes;
  if (up.kind != api::Upload::Kind::GltfJson) return up;
  auto json = nlohmann::json::parse(bytes, nullptr, false);
  if (!json.is_object()) return up;
  for (const char* array : {"buffers", "images"}) {
    if (!json.contains(array) || !json[array].is_array()) continue;
    for (const auto& item : json[array]) {
      if (!item.is_object() || !item.contains("uri") || !item["uri"].is_string()) continue;
      const std::string uri = item["uri"].get<std::string>();
      if (uri.rfind("data:", 0) == 0) continue;
      const std::string name = percent_decode(uri);
      if (name.find("..") != std::string::npos || fs::path(name).is_absolute()) continue;
      std::string data;
      if (read_file(path.parent_path() / name, data)) up.resources[name] = std::move(data);
    }
  }
  return up;
}

std::string safe_stem(const fs::path& p) {
  std::string s = p.stem().string();
  for (char& c : s)
    if (!std::isalnum((unsigned char)c) && c != '-' && c != '_') c = '_';
  return s;
}

void print_error(const api::ApiError& e) {
  std::cerr << "swatchd: error " << api::code_name(e.code) << ": " << e.detail;
  if (!e.pointer.empty()) std::cerr << " (at " << e.pointer << ")";
  std::cerr << "\n";
}

// Consumes a limit flag at argv[i] if it is one. Returns false on a bad value.
bool take_limit_flag(const std::string& arg, const char* value, api::Limits& limits,
                     bool& consumed) {
  consumed = false;
  for (const auto& f : limit_flags()) {
    if (arg == std::string("--") + f.flag) {
      unsigned long long n;
      if (!value || !parse_count(value, n)) {
        std::cerr << "swatchd: " << arg << " needs a whole number\n";
        return false;
      }
      f.set(limits, n);
      consumed = true;
    }
  }
  return true;
}

// Walks argv[2..]: --help prints `help`, limit flags set `limits`, and every other argument goes
// to `other(arg, next, i)` (which may advance i past a value, and returns false to fail with
// exit code 2). Returns the exit code to end with, or -1 when the command should go on.
template <class Other>
int walk_flags(int argc, char** argv, const std::string& help, api::Limits& limits, Other other) {
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    const char* next = i + 1 < argc ? argv[i + 1] : nullptr;
    if (a == "--help" || a == "-h") {
      std::cout << help;
      return 0;
    }
    bool consumed = false;
    if (!take_limit_flag(a, next, limits, consumed)) return 2;
    if (consumed) {
      ++i;
      continue;
    }
    if (!other(a, next, i)) return 2;
  }
  return -1;
}

api::Expected<std::unique_ptr<compute::Renderer>> make_renderer() {
  compute::RendererConfig rc;
  if (const char* dev = std::getenv("SWATCHD_VK_DEVICE")) rc.device_substring = dev;
  return compute::create_vulkan_renderer(rc);
}

int run_render(int argc, char** argv) {
  server::ServiceConfig config;
  if (!limits_from_environment(config.limits)) return 2;
  std::vector<std::string> files;
  api::Params params;
  fs::path out_dir = ".";
  std::optional<std::string> env_file;
  static const std::vector<std::string> option_flags = {"ior",
                                                        "material",
                                                        "size",
                                                        "format",
                                                        "environment",
                                                        "background",
                                                        "tonemap",
                                                        "model",
                                                        "quality",
                                                        "integrator",
                                                        "samples",
                                                        "aa",
                                                        "env_width",
                                                        "prefilter_samples",
                                                        "specular_levels",
                                                        "precision",
                                                        "seed",
                                                        "lighting",
                                                        "bounces",
                                                        "transmission_samples"};
  const int flags =
      walk_flags(argc, argv, render_help(), config.limits,
                 [&](const std::string& a, const char* next, int& i) {
                   if (a == "--strict") {
                     params.push_back({"strict", "true"});
                     return true;
                   }
                   const bool takes_value =
                       a == "--out" || a == "--env-file" || a == "--env-dir" ||
                       (a.rfind("--", 0) == 0 && std::find(option_flags.begin(), option_flags.end(),
                                                           a.substr(2)) != option_flags.end());
                   if (takes_value) {
                     if (!next) {
                       std::cerr << "swatchd: " << a << " needs a value\n";
                       return false;
                     }
                     if (a == "--out")
                       out_dir = next;
                     else if (a == "--env-dir")
                       config.environment_dir = next;
                     else if (a == "--env-file")
                       env_file = next;
                     else
                       params.push_back({a.substr(2), next});
                     ++i;
                     return true;
                   }
                   if (a.rfind("--", 0) == 0) {
                     std::cerr << "swatchd: unknown option " << a << "\n" << render_help();
                     return false;
                   }
                   files.push_back(a);
                   return true;
                 });
  if (flags >= 0) return flags;
  if (files.empty()) {
    std::cerr << render_help();
    return 2;
  }
  std::optional<std::string> env_bytes;
  if (env_file) {
    std::string b;
    if (!read_file(*env_file, b)) {
      std::cerr << "swatchd: cannot read " << *env_file << "\n";
      return 1;
    }
    env_bytes = std::move(b);
  }
  auto renderer = make_renderer();
  if (!renderer) {
    print_error(renderer.error());
    return 1;
  }
  server::SwatchService service(**renderer, config);
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  int failures = 0;
  for (const auto& file : files) {
    std::string bytes;
    if (!read_file(file, bytes)) {
      std::cerr << "swatchd: cannot read " << file << "\n";
      ++failures;
      continue;
    }
    server::SwatchRequest req{upload_from_file(file, bytes), params, env_bytes};
    auto r = service.render(req);
    if (!r) {
      std::cerr << file << ": ";
      print_error(r.error());
      ++failures;
      continue;
    }
    const std::string ext = r->options.format == api::Format::Png ? ".png" : ".exr";
    const std::string stem = safe_stem(file);
    auto write = [&](const fs::path& p, const std::string& data) {
      std::ofstream o(p, std::ios::binary);
      o << data;
      return bool(o);
    };
    for (std::size_t i = 0; i < r->plan.swatches.size(); ++i) {
      const auto& s = r->plan.swatches[i];
      char ior[32];
      std::snprintf(ior, sizeof ior, "%g", s.ior);
      auto img = service.encode_swatch(*r, i);
      if (!img) {
        print_error(img.error());
        ++failures;
        continue;
      }
      const fs::path p = out_dir / (stem + "_m" + std::to_string(s.material) + "_ior" + ior + ext);
      if (!write(p, *img)) ++failures;
      for (const auto& w : s.warnings)
        std::cerr << p.string() << ": warning " << w.code << ": " << w.detail << "\n";
    }
    for (const auto& w : r->asset.warnings)
      std::cerr << file << ": warning " << w.code << ": " << w.detail << "\n";
    auto sheet = service.encode_sheet(*r);
    if (!sheet) {
      print_error(sheet.error());
      ++failures;
      continue;
    }
    const fs::path sp = out_dir / (stem + "_sheet" + ext);
    if (!write(sp, *sheet)) ++failures;
    std::printf("%s: %d materials x %d IORs -> %s (render %.1f ms, %d dispatches)\n", file.c_str(),
                r->plan.rows, r->plan.columns, sp.string().c_str(), r->timings.render_ms,
                r->images.dispatches);
  }
  return failures ? 1 : 0;
}

int run_serve(int argc, char** argv) {
  server::ServiceConfig config;
  server::HttpConfig http;
  server::apply_cpu_quota(http);  // LP_NUM_THREADS and default render slots; flags override
  if (!limits_from_environment(config.limits)) return 2;
  if (const char* h = std::getenv("SWATCHD_HOST")) http.host = h;
  if (const char* p = std::getenv("SWATCHD_PORT")) http.port = std::atoi(p);
  if (const char* d = std::getenv("SWATCHD_ENV_DIR")) config.environment_dir = d;
  const int flags = walk_flags(
      argc, argv, serve_help(), config.limits, [&](const std::string& a, const char* next, int& i) {
        if (!next) {
          std::cerr << "swatchd: unknown or incomplete option " << a << "\n" << serve_help();
          return false;
        }
        unsigned long long n = 0;
        if (a == "--host")
          http.host = next;
        else if (a == "--env-dir")
          config.environment_dir = next;
        else if ((a == "--port" || a == "--max-concurrent" || a == "--max-queued") &&
                 parse_count(next, n)) {
          if (a == "--port")
            http.port = int(n);
          else if (a == "--max-concurrent")
            http.max_concurrent_renders = std::max(1, int(n));
          else
            http.max_queued = int(n);
        } else {
          std::cerr << "swatchd: unknown or bad option " << a << " " << next << "\n"
                    << serve_help();
          return false;
        }
        ++i;
        return true;
      });
  if (flags >= 0) return flags;

  // SIGINT/SIGTERM are taken by a thread with sigwait: a graceful stop, not async-signal code.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  auto renderer = make_renderer();
  if (!renderer) {
    print_error(renderer.error());
    return 1;
  }
  const auto info = (*renderer)->device_info();
  server::SwatchService service(**renderer, config);
  server::HttpServer server(service, http);
  if (!server.bind_to_port(http.host, http.port)) {
    std::cerr << "swatchd: cannot listen on " << http.host << ":" << http.port << "\n";
    return 1;
  }
  std::thread waiter([&] {
    int sig = 0;
    sigwait(&signals, &sig);
    std::fprintf(stderr, "swatchd: signal %d, stopping\n", sig);
    server.stop();
  });
  std::fprintf(stderr, "swatchd: listening on http://%s:%d (device: %s)\n", http.host.c_str(),
               server.port(), info.device_name.c_str());
  const bool ok = server.listen_after_bind();
  pthread_kill(waiter.native_handle(), SIGTERM);  // wakes the waiter if listen ended by itself
  waiter.join();
  return ok ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << kUsage;
    return 2;
  }
  const std::string cmd = argv[1];
  if (cmd == "serve") return run_serve(argc, argv);
  if (cmd == "render") return run_render(argc, argv);
  if (cmd == "health") return server::run_health(argc, argv);
  if (cmd == "worker") return server::worker_main(argc, argv, make_renderer);  // the pool starts it
  if (cmd == "--help" || cmd == "-h" || cmd == "help") {
    std::cout << kUsage;
    return 0;
  }
  std::cerr << "swatchd: unknown command '" << cmd << "'\n" << kUsage;
  return 2;
}
