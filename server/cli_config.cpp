#include "server/cli_config.hpp"

#include <algorithm>
#include <cstdlib>
#include <sstream>

namespace swatchd::cli {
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

const std::vector<std::string>& render_option_flags() {
  static const std::vector<std::string> flags = {"ior",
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

Exit fail(std::string message) {
  return Exit{2, "", "swatchd: " + std::move(message) + "\n"};
}

// Limits from SWATCHD_* environment variables; flags override them later.
std::optional<Exit> limits_from_environment(const EnvLookup& env, api::Limits& limits) {
  for (const auto& f : limit_flags()) {
    if (const char* v = env(f.env)) {
      unsigned long long n;
      if (!parse_count(v, n)) return fail(std::string(f.env) + "=" + v + " is not a whole number");
      f.set(limits, n);
    }
  }
  return std::nullopt;
}

std::string limits_help() {
  std::ostringstream ss;
  const api::Limits defaults;
  for (const auto& f : limit_flags())
    ss << "  --" << f.flag << " N  (" << f.env << ", default " << f.get(defaults) << "): " << f.help
       << "\n";
  return ss.str();
}

// The flag walk both commands share. `other(arg, next)` handles what is not --help or a limit
// flag and returns how many arguments it took (1 or 2), or an Exit.
using Other = std::function<std::variant<int, Exit>(const std::string&, const std::string*)>;

std::optional<Exit> walk_flags(const std::vector<std::string>& args, const std::string& help,
                               api::Limits& limits, const Other& other) {
  for (std::size_t i = 0; i < args.size();) {
    const std::string& a = args[i];
    const std::string* next = i + 1 < args.size() ? &args[i + 1] : nullptr;
    if (a == "--help" || a == "-h") return Exit{0, help, ""};
    const auto limit =
        std::find_if(limit_flags().begin(), limit_flags().end(),
                     [&](const LimitFlag& f) { return a == std::string("--") + f.flag; });
    if (limit != limit_flags().end()) {
      unsigned long long n;
      if (!next || !parse_count(*next, n)) return fail(a + " needs a whole number");
      limit->set(limits, n);
      i += 2;
      continue;
    }
    auto taken = other(a, next);
    if (auto* e = std::get_if<Exit>(&taken)) return *e;
    i += static_cast<std::size_t>(std::get<int>(taken));
  }
  return std::nullopt;
}

}  // namespace

compute::RendererConfig renderer_from_environment(const EnvLookup& env) {
  compute::RendererConfig rc;
  if (const char* dev = env("SWATCHD_VK_DEVICE")) rc.device_substring = dev;
  return rc;
}

EnvLookup process_environment() {
  return [](const char* name) -> const char* { return std::getenv(name); };
}

std::string usage() {
  return "usage: swatchd serve [options]      run the HTTP service\n"
         "       swatchd render FILE... [options]  render swatches to files, no HTTP\n"
         "       swatchd health [--port P]       exit 0 when GET /readyz answers 200\n"
         "       swatchd COMMAND --help\n";
}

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

std::variant<ServeConfig, Exit> parse_serve(const std::vector<std::string>& args,
                                            const EnvLookup& env, ServeConfig defaults) {
  ServeConfig c = std::move(defaults);
  if (auto e = limits_from_environment(env, c.service.limits)) return *e;
  if (const char* h = env("SWATCHD_HOST")) c.http.host = h;
  if (const char* p = env("SWATCHD_PORT")) c.http.port = std::atoi(p);
  if (const char* d = env("SWATCHD_ENV_DIR")) c.service.environment_dir = d;
  c.renderer = renderer_from_environment(env);
  const auto other = [&](const std::string& a, const std::string* next) -> std::variant<int, Exit> {
    if (!next) {
      Exit e = fail("unknown or incomplete option " + a);
      e.err += serve_help();
      return e;
    }
    unsigned long long n = 0;
    if (a == "--host") {
      c.http.host = *next;
    } else if (a == "--env-dir") {
      c.service.environment_dir = *next;
    } else if ((a == "--port" || a == "--max-concurrent" || a == "--max-queued") &&
               parse_count(*next, n)) {
      if (a == "--port")
        c.http.port = static_cast<int>(n);
      else if (a == "--max-concurrent")
        c.http.max_concurrent_renders = std::max(1, static_cast<int>(n));
      else
        c.http.max_queued = static_cast<int>(n);
    } else {
      Exit e = fail("unknown or bad option " + a + " " + *next);
      e.err += serve_help();
      return e;
    }
    return 2;
  };
  if (auto e = walk_flags(args, serve_help(), c.service.limits, other)) return *e;
  return c;
}

std::variant<RenderConfig, Exit> parse_render(const std::vector<std::string>& args,
                                              const EnvLookup& env) {
  RenderConfig c;
  if (auto e = limits_from_environment(env, c.service.limits)) return *e;
  c.renderer = renderer_from_environment(env);
  const auto& options = render_option_flags();
  const auto other = [&](const std::string& a, const std::string* next) -> std::variant<int, Exit> {
    if (a == "--strict") {
      c.params.push_back({"strict", "true"});
      return 1;
    }
    const bool option = a.rfind("--", 0) == 0 &&
                        std::find(options.begin(), options.end(), a.substr(2)) != options.end();
    if (a == "--out" || a == "--env-file" || a == "--env-dir" || option) {
      if (!next) return fail(a + " needs a value");
      if (a == "--out")
        c.out_dir = *next;
      else if (a == "--env-dir")
        c.service.environment_dir = *next;
      else if (a == "--env-file")
        c.env_file = *next;
      else
        c.params.push_back({a.substr(2), *next});
      return 2;
    }
    if (a.rfind("--", 0) == 0) {
      Exit e = fail("unknown option " + a);
      e.err += render_help();
      return e;
    }
    c.files.push_back(a);
    return 1;
  };
  if (auto e = walk_flags(args, render_help(), c.service.limits, other)) return *e;
  if (c.files.empty()) return Exit{2, "", render_help()};
  return c;
}

void print_error(std::ostream& out, const api::ApiError& e) {
  out << "swatchd: error " << api::code_name(e.code) << ": " << e.detail;
  if (!e.pointer.empty()) out << " (at " << e.pointer << ")";
  out << "\n";
}

}  // namespace swatchd::cli
