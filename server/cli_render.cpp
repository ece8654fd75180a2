#include "server/cli_render.hpp"

#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "api/percent_encoding.hpp"
#include "server/cli_progress.hpp"
#include "server/output_format.hpp"
#include "server/render_inputs.hpp"
#include "server/scheduler.hpp"

namespace swatchd::cli {
namespace {

namespace fs = std::filesystem;

bool read_file(const fs::path& p, std::string& out) {
  std::ifstream in(p, std::ios::binary);
  if (!in) return false;
  std::ostringstream ss;
  ss << in.rdbuf();
  out = ss.str();
  return true;
}

bool write_file(const fs::path& p, const std::string& data) {
  std::ofstream o(p, std::ios::binary);
  o << data;
  return bool(o);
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
      // A broken escape is left to the loader, which refuses the uri.
      const auto decoded = api::percent_decode(uri);
      if (!decoded) continue;
      const std::string& name = *decoded;
      if (name.find("..") != std::string::npos || fs::path(name).is_absolute()) continue;
      std::string data;
      if (read_file(path.parent_path() / name, data)) up.resources[name] = std::move(data);
    }
  }
  return up;
}

// The scheduler's backend in this process: the Vulkan renderer, one batch at a time. The
// scheduler in front of it merges the swatches of files rendered at once into shared batches.
class LocalBackend final : public server::RenderBackend {
 public:
  explicit LocalBackend(compute::Renderer& renderer) : renderer_(renderer) {}
  api::Expected<compute::RenderResult> render(const compute::RenderBatch& batch,
                                              server::Clock::time_point) override {
    return renderer_.render(batch);
  }
  int workers() const override { return 1; }

 private:
  compute::Renderer& renderer_;
};

// What became of one input, for the manifest and the exit code.
struct FileOutcome {
  enum class State { Rendered, BadInput, Failed } state = State::Rendered;
  nlohmann::json entry;  // the manifest's record of the file
  int warnings = 0;
};

nlohmann::json warnings_json(const api::Warnings& warnings) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& w : warnings) {
    nlohmann::json j = {{"code", w.code}, {"detail", w.detail}};
    if (!w.pointer.empty()) j["pointer"] = w.pointer;
    out.push_back(std::move(j));
  }
  return out;
}

nlohmann::json error_json(const api::ApiError& e) {
  nlohmann::json j = {{"code", api::code_name(e.code)}, {"detail", e.detail}};
  if (!e.field.empty()) j["field"] = e.field;
  if (!e.pointer.empty()) j["pointer"] = e.pointer;
  return j;
}

std::string ior_text(double ior) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", ior);
  return buf;
}

// Renders one input and writes its images; every failure is in the outcome.
FileOutcome render_one(server::SwatchService& service, const RenderConfig& config,
                       const RenderInput& input, const std::optional<std::string>& env_bytes,
                       const api::Params& params, Progress& progress) {
  FileOutcome out;
  out.entry = {{"file", input.path.string()}};
  const auto fail = [&](FileOutcome::State state, nlohmann::json error) {
    out.state = state;
    out.entry["status"] = state == FileOutcome::State::BadInput ? "bad_input" : "failed";
    out.entry["error"] = std::move(error);
    progress.file_done(input.path.string() + ": not rendered (" +
                           out.entry["error"].value("code", "") +
                           "): " + out.entry["error"].value("detail", ""),
                       true);
    return out;
  };
  std::string bytes;
  if (!input.error.empty())
    return fail(FileOutcome::State::BadInput, {{"code", "unreadable"}, {"detail", input.error}});
  if (!read_file(input.path, bytes))
    return fail(FileOutcome::State::BadInput,
                {{"code", "unreadable"}, {"detail", "the file cannot be read"}});
  server::SwatchRequest req{upload_from_file(input.path, bytes), params, env_bytes};
  auto r = service.render(req);
  if (!r) {
    // A 4xx is the file's fault (a bad glTF, a limit); a 5xx is the renderer's.
    const bool bad_input = api::http_status(r.error().code) < 500;
    return fail(bad_input ? FileOutcome::State::BadInput : FileOutcome::State::Failed,
                error_json(r.error()));
  }
  const std::string ext = server::file_extension(r->options.format);
  out.entry["warnings"] = warnings_json(r->asset.warnings);
  out.warnings = int(r->asset.warnings.size());
  for (const auto& w : r->asset.warnings)
    progress.message(input.path.string() + ": warning " + w.code + ": " + w.detail);
  std::string sheet_path;
  if (config.sheet) {
    auto sheet = service.encode_sheet(*r);
    if (!sheet) return fail(FileOutcome::State::Failed, error_json(sheet.error()));
    sheet_path = (config.out_dir / (input.stem + "_sheet" + ext)).string();
    if (!write_file(sheet_path, *sheet))
      return fail(FileOutcome::State::Failed,
                  {{"code", "write_failed"}, {"detail", "cannot write " + sheet_path}});
    out.entry["sheet"] = sheet_path;
  }
  nlohmann::json swatches = nlohmann::json::array();
  for (std::size_t i = 0; i < r->plan.swatches.size(); ++i) {
    const auto& s = r->plan.swatches[i];
    const auto& m = r->asset.materials[s.material];
    std::string path = sheet_path;
    if (!config.sheet) {
      auto img = service.encode_swatch(*r, i);
      if (!img) return fail(FileOutcome::State::Failed, error_json(img.error()));
      path = (config.out_dir /
              (input.stem + "_m" + std::to_string(s.material) + "_ior" + ior_text(s.ior) + ext))
                 .string();
      if (!write_file(path, *img))
        return fail(FileOutcome::State::Failed,
                    {{"code", "write_failed"}, {"detail", "cannot write " + path}});
    }
    for (const auto& w : s.warnings)
      progress.message(path + ": warning " + w.code + ": " + w.detail);
    out.warnings += int(s.warnings.size());
    swatches.push_back({{"material", {{"index", m.index}, {"name", m.name}}},
                        {"ior", s.ior},
                        {"f0", s.f0},
                        {"path", path},
                        {"row", s.row},
                        {"column", s.column},
                        {"warnings", warnings_json(s.warnings)}});
  }
  out.entry["status"] = "rendered";
  out.entry["swatches"] = std::move(swatches);
  char line[160];
  std::snprintf(line, sizeof line, ": %d materials x %d IORs (render %.1f ms, %d dispatches)",
                r->plan.rows, r->plan.columns, r->timings.render_ms, r->images.dispatches);
  progress.file_done(input.path.string() + line);
  return out;
}

// The CLI's own --strict (all files still render; warnings make the exit code 1): taken out of
// the options, which would otherwise refuse a file with warnings.
bool take_strict(api::Params& params) {
  bool strict = false;
  std::erase_if(params, [&](const auto& p) {
    if (p.first != "strict") return false;
    strict = p.second == "true";
    return true;
  });
  return strict;
}

}  // namespace

int run_render(const RenderConfig& config) {
  api::Params params = config.params;
  const bool strict = take_strict(params);
  // Options are the same for every file: a bad one is refused before anything renders.
  if (auto o = api::parse_options(params, config.service.limits); !o) {
    print_error(std::cerr, o.error());
    return 2;
  }
  std::optional<std::string> env_bytes;
  if (config.env_file) {
    std::string b;
    if (!read_file(*config.env_file, b)) {
      std::cerr << "swatchd: cannot read " << *config.env_file << "\n";
      return 2;
    }
    env_bytes = std::move(b);
  }
  const std::vector<RenderInput> inputs = expand_inputs(config.files);
  std::error_code ec;
  fs::create_directories(config.out_dir, ec);
  if (ec) {
    std::cerr << "swatchd: cannot create " << config.out_dir.string() << ": " << ec.message()
              << "\n";
    return 3;
  }
  auto renderer = compute::create_vulkan_renderer(config.renderer);
  if (!renderer) {
    print_error(std::cerr, renderer.error());
    return 3;
  }
  LocalBackend backend(**renderer);
  server::SchedulerConfig sc;
  sc.budget_ms = 1e12;                       // a batch job has no request budget
  sc.max_deadline = std::chrono::hours(24);  // nor a deadline
  sc.max_queued = config.jobs;
  sc.short_ms = 1e12;  // every render is in the lane that batches
  sc.batch_window = std::chrono::milliseconds(20);
  std::vector<FileOutcome> outcomes(inputs.size());
  int dispatches = 0, coalesced = 0;
  {
    server::Scheduler scheduler(backend, **renderer, sc);
    server::SwatchService service(scheduler, config.service);
    Progress progress(stderr, config.progress_bar && isatty(fileno(stderr)), int(inputs.size()));
    std::atomic<std::size_t> next{0};
    std::vector<std::thread> threads;
    for (int t = 0; t < std::min<int>(config.jobs, int(inputs.size())); ++t)
      threads.emplace_back([&] {
        for (std::size_t i; (i = next.fetch_add(1)) < inputs.size();)
          outcomes[i] = render_one(service, config, inputs[i], env_bytes, params, progress);
      });
    for (auto& t : threads) t.join();
    dispatches = scheduler.stats().dispatches;
    coalesced = scheduler.stats().coalesced;
  }
  int rendered = 0, bad = 0, failed = 0, warnings = 0;
  nlohmann::json files = nlohmann::json::array();
  for (FileOutcome& o : outcomes) {
    rendered += o.state == FileOutcome::State::Rendered;
    bad += o.state == FileOutcome::State::BadInput;
    failed += o.state == FileOutcome::State::Failed;
    warnings += o.warnings;
    files.push_back(std::move(o.entry));
  }
  const nlohmann::json manifest = {{"files", std::move(files)},
                                   {"summary",
                                    {{"rendered", rendered},
                                     {"bad_input", bad},
                                     {"failed", failed},
                                     {"warnings", warnings},
                                     {"dispatches", dispatches},
                                     {"coalesced", coalesced}}}};
  const fs::path manifest_path = config.out_dir / "manifest.json";
  // A file name need not be UTF-8: such bytes become U+FFFD rather than an exception.
  const std::string text = manifest.dump(2, ' ', false, nlohmann::json::error_handler_t::replace);
  const bool manifest_ok = write_file(manifest_path, text + "\n");
  std::printf("%d rendered, %d bad, %d failed, %d warnings; %d dispatches -> %s\n", rendered, bad,
              failed, warnings, dispatches, manifest_path.string().c_str());
  if (failed > 0 || !manifest_ok) return 3;
  if (bad > 0) return 2;
  if (strict && warnings > 0) return 1;
  return 0;
}

}  // namespace swatchd::cli
