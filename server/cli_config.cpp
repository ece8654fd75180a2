#include "server/cli_config.hpp"

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <type_traits>

#include "api/option_table.hpp"
#include "compute/pipeline_cache.hpp"
#include "server/cli_help.hpp"
#include "server/redis_client.hpp"

namespace swatchd::cli {
namespace {

bool parse_count(const std::string& text, unsigned long long& out) {
  if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos) return false;
  try {
    out = std::stoull(text);
  } catch (...) {
    return false;
  }
  return true;
}

Exit fail(std::string message, const std::string& help = "") {
  return Exit{2, "", "swatchd: " + std::move(message) + "\n" + help};
}

const ServeSetting* find_setting(std::string_view flag) {
  for (const ServeSetting& s : serve_settings()) {
    if (!s.flag.empty() && s.flag == flag) return &s;
  }
  return nullptr;
}

const api::LimitSpec* find_limit(std::string_view flag) {
  for (const api::LimitSpec& l : api::kLimitTable) {
    if (l.flag == flag) return &l;
  }
  return nullptr;
}

// Limits from SWATCHD_* environment variables; flags override them later.
std::optional<Exit> limits_from_environment(const EnvLookup& env, api::Limits& limits) {
  for (const api::LimitSpec& l : api::kLimitTable) {
    if (const char* v = env(std::string(l.env).c_str())) {
      unsigned long long n;
      if (!parse_count(v, n)) return fail(std::string(l.env) + "=" + v + " is not a whole number");
      l.set(limits, n);
    }
  }
  return std::nullopt;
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
    const api::LimitSpec* limit = a.rfind("--", 0) == 0 ? find_limit(a.substr(2)) : nullptr;
    if (limit != nullptr) {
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

bool set_count(int& field, const std::string& text, int at_least) {
  unsigned long long n = 0;
  if (!parse_count(text, n)) return false;
  field = std::max(at_least, static_cast<int>(std::min<unsigned long long>(n, 1u << 30)));
  return true;
}

// A whole number into a std::chrono duration or an unsigned field (capped at 2^40).
template <class T>
bool set_amount(T& field, const std::string& text) {
  unsigned long long n = 0;
  if (!parse_count(text, n)) return false;
  n = std::min<unsigned long long>(n, 1ull << 40);
  if constexpr (std::is_integral_v<T>)
    field = static_cast<T>(n);
  else
    field = T(static_cast<typename T::rep>(n));
  return true;
}

template <class T>
std::string show_amount(const T& field) {
  if constexpr (std::is_integral_v<T>)
    return std::to_string(field);
  else
    return std::to_string(field.count());
}

// A row of serve_settings() for a whole-number field of ServeConfig (`at`: where it is).
#define SWATCHD_AMOUNT_ROW(flag, env, help, at)                                                   \
  ServeSetting {                                                                                  \
    flag, env, "N", help, [](ServeConfig& c, const std::string& v) { return set_amount(at, v); }, \
        [](const ServeConfig& c) { return show_amount(at); }                                      \
  }

}  // namespace

compute::RendererConfig renderer_from_environment(const EnvLookup& env) {
  compute::RendererConfig rc{{}, server::load_environment_file};
  if (const char* dev = env("SWATCHD_VK_DEVICE")) rc.device_substring = dev;
  rc.cache_dir = compute::pipeline_cache_dir(env);
  rc.seed_dir = compute::seed_cache_dir(env, compute::running_executable());
  // A worker's resident limit, which the pool sets in its environment (server/render_stack.cpp).
  unsigned long long limit_mb = 0;
  if (const char* mb = env("SWATCHD_WORKER_MEMORY_MB"); mb && parse_count(mb, limit_mb))
    rc.max_idle_buffer_bytes = compute::idle_buffer_bytes_for(limit_mb);
  return rc;
}

EnvLookup process_environment() {
  return [](const char* name) -> const char* { return std::getenv(name); };
}

const std::vector<ServeSetting>& serve_settings() {
  static const std::vector<ServeSetting> settings = {
      {"host", "SWATCHD_HOST", "H", "address to listen on",
       [](ServeConfig& c, const std::string& v) {
         c.http.host = v;
         return true;
       },
       [](const ServeConfig& c) { return c.http.host; }},
      {"port", "SWATCHD_PORT", "P", "port to listen on",
       [](ServeConfig& c, const std::string& v) { return set_count(c.http.port, v, 0); },
       [](const ServeConfig& c) { return std::to_string(c.http.port); }},
      {"env-dir", "SWATCHD_ENV_DIR", "DIR", "folder of `.hdr`/`.exr` maps selectable by file stem",
       [](ServeConfig& c, const std::string& v) {
         c.service.environment_dir = v;
         return true;
       },
       [](const ServeConfig& c) { return c.service.environment_dir; }, "none"},
      {"result-cache-dir", "SWATCHD_RESULT_CACHE_DIR", "DIR",
       "folder that keeps rendered answers across restarts (bounded by "
       "`--result-cache-disk-bytes`)",
       [](ServeConfig& c, const std::string& v) {
         c.service.result_cache_dir = v;
         return true;
       },
       [](const ServeConfig& c) { return c.service.result_cache_dir; }, "none"},
      {"auth-tokens-file", "SWATCHD_AUTH_TOKENS_FILE", "F",
       "bearer tokens, one a line, re-read on SIGHUP; without it no route needs a token",
       [](ServeConfig& c, const std::string& v) {
         c.auth.tokens_file = v;
         return true;
       },
       [](const ServeConfig& c) { return c.auth.tokens_file; }, "none"},
      {"auth-metrics", "SWATCHD_AUTH_METRICS", "B", "`true`: /metrics needs a token too",
       [](ServeConfig& c, const std::string& v) {
         c.auth.protect_metrics = v == "true";
         return v == "true" || v == "false";
       },
       [](const ServeConfig& c) { return std::string(c.auth.protect_metrics ? "true" : "false"); }},
      {"max-concurrent", "SWATCHD_MAX_CONCURRENT", "N",
       "HTTP threads = this + max-queued + 4 (renders at once: --workers)",
       [](ServeConfig& c, const std::string& v) {
         return set_count(c.http.max_concurrent_renders, v, 1);
       },
       [](const ServeConfig& c) { return std::to_string(c.http.max_concurrent_renders); }},
      {"max-queued", "SWATCHD_MAX_QUEUED", "N",
       "renders waiting for a slot, past it 503 busy (without it, sized from the CPU quota)",
       [](ServeConfig& c, const std::string& v) { return set_count(c.http.max_queued, v, 0); },
       [](const ServeConfig& c) { return std::to_string(c.http.max_queued); }},
      {"workers", "SWATCHD_WORKERS", "N",
       "render worker processes; each has its own Vulkan device and caches",
       [](ServeConfig& c, const std::string& v) { return set_count(c.stack.workers, v, 1); },
       [](const ServeConfig& c) {
         return c.stack.workers > 0 ? std::to_string(c.stack.workers) : std::string();
       },
       "the CPUs (quota) clamped to 2..4; LP_NUM_THREADS per worker = CPUs / workers"},
      SWATCHD_AMOUNT_ROW("worker-memory-mb", "SWATCHD_WORKER_MEMORY_MB",
                         "resident MiB of one worker before it is killed and restarted (0 = none); "
                         "under a container memory limit, at most its share",
                         c.stack.worker_memory_mb),
      SWATCHD_AMOUNT_ROW("render-deadline-ms", "SWATCHD_RENDER_DEADLINE_MS",
                         "the longest a request may queue and render; caps `timeout_ms`",
                         c.stack.render_deadline),
      SWATCHD_AMOUNT_ROW("render-budget-ms", "SWATCHD_RENDER_BUDGET_MS",
                         "estimated render time over which a request is refused with 422",
                         c.stack.render_budget_ms),
      SWATCHD_AMOUNT_ROW("batch-window-us", "SWATCHD_BATCH_WINDOW_US",
                         "dynamic batching: the longest a preview waits for company",
                         c.stack.batch_window),
      {"max-batch", "SWATCHD_MAX_BATCH", "N", "dynamic batching: swatches per dispatch",
       [](ServeConfig& c, const std::string& v) { return set_count(c.stack.max_batch, v, 1); },
       [](const ServeConfig& c) { return std::to_string(c.stack.max_batch); }},
      SWATCHD_AMOUNT_ROW(
          "drain-grace-ms", "SWATCHD_DRAIN_GRACE_MS",
          "after SIGTERM: how long renders and jobs in flight may take before they are cut",
          c.drain_grace),
      {"max-jobs", "SWATCHD_MAX_JOBS", "N",
       "async jobs held (queued, running, finished); past it POST /v1/jobs is 503 busy",
       [](ServeConfig& c, const std::string& v) { return set_count(c.http.jobs.max_jobs, v, 1); },
       [](const ServeConfig& c) { return std::to_string(c.http.jobs.max_jobs); }},
      SWATCHD_AMOUNT_ROW("max-job-bytes", "SWATCHD_MAX_JOB_BYTES",
                         "bytes of the jobs' uploads and results held; past it 503 busy",
                         c.http.jobs.max_bytes),
      SWATCHD_AMOUNT_ROW("job-ttl-s", "SWATCHD_JOB_TTL_S",
                         "seconds a finished job and its result are kept, then 404",
                         c.http.jobs.ttl),
      SWATCHD_AMOUNT_ROW("job-lease-ms", "SWATCHD_JOB_LEASE_MS",
                         "with Redis: a running job's lease; a replica that dies holding it has "
                         "its job queued again (once) this long after",
                         c.http.jobs.lease),
      {"job-threads", "SWATCHD_JOB_THREADS", "N",
       "jobs rendering at once (their renders share the scheduler with /v1/swatches)",
       [](ServeConfig& c, const std::string& v) { return set_count(c.http.jobs.threads, v, 1); },
       [](const ServeConfig& c) {
         return c.http.jobs.threads > 0 ? std::to_string(c.http.jobs.threads) : std::string();
       },
       "the render workers"},
      {"redis-url", "SWATCHD_REDIS_URL", "URL",
       "redis://host[:port][/db]: jobs live in Redis, shared by every replica that names it",
       [](ServeConfig& c, const std::string& v) {
         c.http.redis_url = v;
         return v.empty() || server::parse_redis_url(v).ok();
       },
       [](const ServeConfig& c) { return c.http.redis_url; }, "none: in this process's memory"},
      {"access-log", "SWATCHD_ACCESS_LOG", "on|off",
       "one JSON line per request on stderr (`on` or `off`)",
       [](ServeConfig& c, const std::string& v) {
         if (v != "on" && v != "off") return false;
         c.http.access_log = v == "on";
         return true;
       },
       [](const ServeConfig& c) { return std::string(c.http.access_log ? "on" : "off"); }},
      {"", "SWATCHD_VK_DEVICE", "", "substring of the Vulkan device name",
       [](ServeConfig& c, const std::string& v) {
         c.renderer.device_substring = v;
         return true;
       },
       [](const ServeConfig& c) { return c.renderer.device_substring; },
       "first device with a compute queue"},
      {"", "SWATCHD_PIPELINE_CACHE_DIR", "",
       "folder of compiled pipelines and tables kept across restarts (`none`: keep nothing)",
       [](ServeConfig& c, const std::string& v) {
         c.renderer.cache_dir = v == "none" ? std::string() : v;
         return true;
       },
       [](const ServeConfig& c) { return c.renderer.cache_dir; }, compute::kPipelineCacheDefault},
      {"", "SWATCHD_SEED_DIR", "",
       "read-only folder of the same files, made at build time by `swatchd seed` (`none`: no seed)",
       [](ServeConfig& c, const std::string& v) {
         c.renderer.seed_dir = v == "none" ? std::string() : v;
         return true;
       },
       [](const ServeConfig& c) { return c.renderer.seed_dir; }, compute::kSeedDirDefault},
  };
  return settings;
}
#undef SWATCHD_AMOUNT_ROW

const std::vector<RenderFlag>& render_flags() {
  static const std::vector<RenderFlag> flags = {
      {"out", "DIR", "output folder, with manifest.json (default .)",
       [](RenderConfig& c, const std::string& v) {
         c.out_dir = v;
         return true;
       }},
      {"env-file", "F", "an equirectangular .hdr/.exr to light with",
       [](RenderConfig& c, const std::string& v) {
         c.env_file = v;
         return true;
       }},
      {"env-dir", "DIR", "folder of .hdr/.exr maps selectable as --environment <file stem>",
       [](RenderConfig& c, const std::string& v) {
         c.service.environment_dir = v;
         return true;
       }},
      {"jobs", "N", "files rendered at once, 1..64; their swatches share batches (default 2)",
       [](RenderConfig& c, const std::string& v) {
         int n = 0;
         const auto r = std::from_chars(v.data(), v.data() + v.size(), n);
         if (r.ec != std::errc() || r.ptr != v.data() + v.size() || n < 1 || n > 64) return false;
         c.jobs = n;
         return true;
       }},
      {"sheet", "", "one sheet per file (rows = materials, columns = IORs), not one per swatch",
       [](RenderConfig& c, const std::string&) {
         c.sheet = true;
         return true;
       }},
      {"no-progress", "", "plain lines, no progress bar, even on a terminal",
       [](RenderConfig& c, const std::string&) {
         c.progress_bar = false;
         return true;
       }},
  };
  return flags;
}

std::variant<ServeConfig, Exit> parse_serve(const std::vector<std::string>& args,
                                            const EnvLookup& env, ServeConfig defaults) {
  ServeConfig c = std::move(defaults);
  if (auto e = limits_from_environment(env, c.service.limits)) return *e;
  for (const ServeSetting& s : serve_settings()) {
    const char* v = env(std::string(s.env).c_str());
    if (v != nullptr && !s.apply(c, v)) return fail(std::string(s.env) + "=" + v + " is not valid");
  }
  const std::string help = serve_help();
  const auto other = [&](const std::string& a, const std::string* next) -> std::variant<int, Exit> {
    if (!next) return fail("unknown or incomplete option " + a, help);
    const ServeSetting* s = a.rfind("--", 0) == 0 ? find_setting(a.substr(2)) : nullptr;
    if (s == nullptr || !s->apply(c, *next))
      return fail("unknown or bad option " + a + " " + *next, help);
    return 2;
  };
  if (auto e = walk_flags(args, help, c.service.limits, other)) return *e;
  return c;
}

std::variant<RenderConfig, Exit> parse_render(const std::vector<std::string>& args,
                                              const EnvLookup& env) {
  RenderConfig c;
  if (auto e = limits_from_environment(env, c.service.limits)) return *e;
  c.renderer = renderer_from_environment(env);
  const std::string help = render_help();
  const auto other = [&](const std::string& a, const std::string* next) -> std::variant<int, Exit> {
    if (a.rfind("--", 0) != 0) {
      c.files.push_back(a);
      return 1;
    }
    const std::string name = a.substr(2);
    const api::OptionSpec* option = api::find_option(name);
    if (option != nullptr && option->cli == api::CliForm::Switch) {
      c.params.push_back({name, "true"});
      return 1;
    }
    const auto flag = std::find_if(render_flags().begin(), render_flags().end(),
                                   [&](const RenderFlag& f) { return f.flag == name; });
    if (flag == render_flags().end() && (option == nullptr || option->cli != api::CliForm::Value))
      return fail("unknown option " + a, help);
    if (flag != render_flags().end() && flag->value_name.empty()) {
      flag->apply(c, "true");
      return 1;
    }
    if (!next) return fail(a + " needs a value");
    if (flag != render_flags().end()) {
      if (!flag->apply(c, *next)) return fail("bad value for " + a + ": " + *next, help);
    } else {
      c.params.push_back({name, *next});
    }
    return 2;
  };
  if (auto e = walk_flags(args, help, c.service.limits, other)) return *e;
  if (c.files.empty()) return Exit{2, "", help};
  return c;
}

void print_error(std::ostream& out, const api::ApiError& e) {
  out << "swatchd: error " << api::code_name(e.code) << ": " << e.detail;
  if (!e.pointer.empty()) out << " (at " << e.pointer << ")";
  out << "\n";
}

}  // namespace swatchd::cli
