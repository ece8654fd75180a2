#include "server/swatch_service.hpp"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <set>

#include "api/base64.hpp"
#include "api/srgb.hpp"
#include "server/environment_files.hpp"
#include "server/image_io.hpp"
#include "server/output_format.hpp"
#include "server/scheduler.hpp"
#include "server/texture_decode.hpp"

namespace swatchd::server {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Shortest text that reads back as exactly v (1.33, not 1.3300000000000001).
std::string format_number(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

nlohmann::json warnings_json(const api::Warnings& warnings) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& w : warnings) {
    nlohmann::json j = {{"code", w.code}, {"detail", w.detail}};
    if (!w.pointer.empty()) j["pointer"] = w.pointer;
    out.push_back(j);
  }
  return out;
}

// Every warning of the request: the asset's, then each swatch's, without repeats.
api::Warnings all_warnings(const RenderedSwatches& r) {
  api::Warnings out = r.asset.warnings;
  std::set<std::string> seen;
  for (const auto& w : out) seen.insert(w.code + w.pointer);
  for (const auto& s : r.plan.swatches)
    for (const auto& w : s.warnings)
      if (seen.insert(w.code + w.pointer).second) out.push_back(w);
  return out;
}

// The linear image as the user sees it in EXR: a colour matte composited in linear light.
std::vector<float> linear_for_output(const compute::LinearImage& img, const api::Background& bg) {
  std::vector<float> px = img.rgba;
  if (bg.kind != api::Background::Kind::Color) return px;
  const float c[3] = {api::srgb_decode(bg.srgb[0]), api::srgb_decode(bg.srgb[1]),
                      api::srgb_decode(bg.srgb[2])};
  for (std::size_t i = 0; i < px.size(); i += 4) {
    const float a = std::clamp(px[i + 3], 0.0f, 1.0f);
    for (int k = 0; k < 3; ++k) px[i + k] += (1.0f - a) * c[k];
    px[i + 3] = 1.0f;
  }
  return px;
}

// One display image (8-bit sRGB, straight alpha) in the request's format; alpha is kept only
// when the background is transparent, the one background that leaves pixels uncovered.
api::Expected<std::string> encode_display(const std::uint8_t* rgba, int w, int h,
                                          const api::SwatchOptions& o) {
  const bool alpha = o.background.kind == api::Background::Kind::Transparent;
  switch (o.format) {
    case api::Format::Webp:
      return encode_webp(rgba, w, h, alpha, o.webp_quality);
    case api::Format::Avif:
      return encode_avif(rgba, w, h, alpha, o.avif_quality);
    case api::Format::Jpeg:
      return encode_jpeg(rgba, w, h, o.jpeg_quality);
    default:
      return encode_png(rgba, w, h, {o.png_compression});
  }
}

// One part's images and figures after the earlier parts': images in job order, times and counts
// summed, the variants' union.
void append(compute::RenderResult& all, compute::RenderResult part) {
  const auto move_into = [](auto& to, auto& from) {
    to.insert(to.end(), std::make_move_iterator(from.begin()), std::make_move_iterator(from.end()));
  };
  move_into(all.linear, part.linear);
  move_into(all.display, part.display);
  move_into(all.job_variants, part.job_variants);
  move_into(all.truncation_max, part.truncation_max);
  move_into(all.truncation, part.truncation);
  all.render_ms += part.render_ms;
  all.tonemap_ms += part.tonemap_ms;
  all.prepare_ms += part.prepare_ms;
  all.compile_ms += part.compile_ms;
  all.queue_ms += part.queue_ms;
  all.dispatches += part.dispatches;
  all.variants_compiled += part.variants_compiled;
  all.environment_hits += part.environment_hits;
  all.environment_misses += part.environment_misses;
  all.samples = part.samples;
  all.std_error_rms = std::max(all.std_error_rms, part.std_error_rms);
  all.std_error_max = std::max(all.std_error_max, part.std_error_max);
  std::set<std::string> variants(all.variants.begin(), all.variants.end());
  variants.insert(part.variants.begin(), part.variants.end());
  all.variants.assign(variants.begin(), variants.end());
}

}  // namespace

std::string server_timing(const Timings& t) {
  char buf[160];
  std::snprintf(buf, sizeof buf,
                "parse;dur=%.2f, render;dur=%.2f, tonemap;dur=%.2f, encode;dur=%.2f", t.parse_ms,
                t.render_ms, t.tonemap_ms, t.encode_ms);
  return buf;
}

SwatchService::SwatchService(compute::Renderer& renderer, ServiceConfig config)
    : renderer_(renderer), config_(std::move(config)) {}

api::Status SwatchService::resolve_environment(const api::SwatchOptions& options,
                                               const SwatchRequest& request,
                                               compute::RenderSettings& settings) const {
  settings.environment = options.environment;
  if (request.environment_bytes) {
    auto img = decode_environment(*request.environment_bytes, config_.limits,
                                  "upload:" + content_hash(*request.environment_bytes));
    if (!img) return img.error();
    settings.custom_environment = std::move(*img);
    return api::ok_status();
  }
  if (options.environment == "upload")
    return api::make_error(api::ErrorCode::InvalidOption,
                           "environment: 'upload' needs a multipart part named 'environment' "
                           "holding a .hdr or .exr file",
                           "environment");
  const auto builtins = renderer_.builtin_environments();
  if (std::find(builtins.begin(), builtins.end(), options.environment) != builtins.end())
    return api::ok_status();  // the renderer knows it
  if (auto file =
          find_environment_file(config_.environment_dir, options.environment, config_.limits)) {
    settings.environment_file = std::move(*file);
    return api::ok_status();
  }
  std::string known;
  for (const auto& b : builtins) known += (known.empty() ? "" : ", ") + b;
  for (const auto& f : environment_file_names(config_.environment_dir)) known += ", " + f;
  return api::make_error(api::ErrorCode::InvalidOption,
                         "environment: '" + options.environment +
                             "' is not a known environment; known: " + known +
                             " (or 'upload' with a multipart part named 'environment')",
                         "environment");
}

api::Expected<compute::RenderResult> SwatchService::render_batch(
    const compute::RenderBatch& batch, std::optional<Clock::time_point> end,
    const RenderProgress& progress) {
  const auto dispatch = [&](const compute::RenderBatch& b) {
    return end ? renderer_.render(b, *end) : renderer_.render(b);
  };
  const int total = static_cast<int>(batch.jobs.size());
  if (progress) progress(0, total);
  if (!progress || total < 2 || !batch_coalescible(batch)) {
    auto images = dispatch(batch);
    if (images && progress) progress(total, total);
    return images;
  }
  // Every swatch renders alike alone or beside others: in parts, each told when it is done.
  const int part = (total + kProgressParts - 1) / kProgressParts;
  compute::RenderResult all;
  for (int at = 0; at < total; at += part) {
    const int upto = std::min(total, at + part);
    compute::RenderBatch piece;
    piece.settings = batch.settings;
    piece.textures = batch.textures;
    piece.deadline = batch.deadline;
    piece.jobs.assign(batch.jobs.begin() + at, batch.jobs.begin() + upto);
    auto images = dispatch(piece);
    if (!images) return images.error();
    append(all, std::move(*images));
    progress(upto, total);
  }
  return all;
}

api::Expected<RenderedSwatches> SwatchService::render(const SwatchRequest& request,
                                                      const RenderProgress& progress) {
  const auto t0 = Clock::now();
  RenderedSwatches r;
  auto options = api::parse_options(request.params, config_.limits);
  if (!options) return options.error();
  r.options = std::move(*options);
  // Unresolved here (no Accept header: the CLI, or a caller that did not negotiate): PNG.
  if (r.options.format == api::Format::Auto) r.options.format = api::Format::Png;
  auto asset = api::load_gltf(request.upload, config_.limits);
  if (!asset) return asset.error();
  r.asset = std::move(*asset);
  auto plan = api::plan_swatches(r.asset, r.options, config_.limits);
  if (!plan) return plan.error();
  r.plan = std::move(*plan);
  compute::RenderBatch batch;
  if (auto env = resolve_environment(r.options, request, batch.settings); !env) return env.error();
  batch.settings.size = r.options.size;
  batch.settings.model = r.options.model;
  batch.settings.environment_rotation = r.options.environment_rotation;
  batch.settings.background = r.options.background;
  batch.settings.tonemap = r.options.tonemap;
  batch.settings.want_display = r.options.format != api::Format::Exr;
  batch.settings.want_linear = r.options.format == api::Format::Exr;
  batch.settings.quality = r.options.quality;
  for (const auto& s : r.plan.swatches)
    batch.jobs.push_back({r.asset.materials[s.material], s.ior});
  // Decode the textures the requested materials sample (and only those); a texture that cannot
  // be used is a warning on its swatches, never a failure.
  auto textures = resolve_textures(r.asset, batch.jobs, config_.limits);
  if (!textures) return textures.error();
  batch.textures = std::move(textures->textures);
  for (std::size_t i = 0; i < r.plan.swatches.size() && i < textures->job_warnings.size(); ++i)
    for (const auto& w : textures->job_warnings[i]) r.plan.swatches[i].warnings.push_back(w);
  if (r.options.strict) {
    const auto warnings = all_warnings(r);
    if (!warnings.empty()) {
      std::string codes;
      for (const auto& w : warnings) codes += (codes.empty() ? "" : ", ") + w.code;
      return api::make_error(api::ErrorCode::StrictWarning,
                             "strict=true and the request has warnings: " + codes +
                                 " (first: " + warnings.front().detail + ")",
                             "strict", warnings.front().pointer);
    }
  }
  r.timings.parse_ms = ms_since(t0);

  // timeout_ms counts from here, once the body has been read; the scheduler caps it.
  auto images = render_batch(
      batch,
      r.options.timeout_ms > 0 ? std::optional(t0 + std::chrono::milliseconds(r.options.timeout_ms))
                               : std::nullopt,
      progress);
  if (!images) return images.error();
  r.images = std::move(*images);
  r.timings.render_ms = r.images.prepare_ms + r.images.render_ms;
  r.timings.tonemap_ms = r.images.tonemap_ms;
  r.timings.queue_ms += r.images.queue_ms;  // a scheduler's queue (a render gate adds its own)
  return r;
}

api::Expected<std::string> SwatchService::encode_swatch(const RenderedSwatches& r,
                                                        std::size_t index) const {
  const int size = r.options.size;
  if (r.options.format != api::Format::Exr)
    return encode_display(r.images.display.at(index).rgba.data(), size, size, r.options);
  const auto px = linear_for_output(r.images.linear.at(index), r.options.background);
  return encode_exr(px.data(), size, size);
}

api::Expected<std::string> SwatchService::encode_sheet(const RenderedSwatches& r) const {
  if (r.plan.swatches.size() == 1) return encode_swatch(r, 0);
  const int size = r.options.size;
  const int w = size * r.plan.columns, h = size * r.plan.rows;
  const bool png = r.options.format != api::Format::Exr;  // an 8-bit display image
  std::vector<std::uint8_t> sheet8(png ? std::size_t(w) * h * 4 : 0);
  std::vector<float> sheetf(png ? 0 : std::size_t(w) * h * 4);
  for (std::size_t i = 0; i < r.plan.swatches.size(); ++i) {
    const auto& s = r.plan.swatches[i];
    if (png) {
      const auto& src = r.images.display[i].rgba;
      for (int y = 0; y < size; ++y)
        std::copy_n(&src[std::size_t(y) * size * 4], size * 4,
                    &sheet8[(std::size_t(s.row * size + y) * w + s.column * size) * 4]);
    } else {
      const auto src = linear_for_output(r.images.linear[i], r.options.background);
      for (int y = 0; y < size; ++y)
        std::copy_n(&src[std::size_t(y) * size * 4], size * 4,
                    &sheetf[(std::size_t(s.row * size + y) * w + s.column * size) * 4]);
    }
  }
  return png ? encode_display(sheet8.data(), w, h, r.options) : encode_exr(sheetf.data(), w, h);
}

api::Expected<SwatchResponse> SwatchService::handle(const SwatchRequest& request,
                                                    const RenderProgress& progress) {
  auto rendered = render(request, progress);
  if (!rendered) return rendered.error();
  const RenderedSwatches& r = *rendered;
  const auto t_encode = Clock::now();
  SwatchResponse resp;
  resp.warnings = all_warnings(r);
  const char* image_type = media_type(r.options.format);

  if (r.options.layout == api::Layout::Sheet) {
    auto body = encode_sheet(r);
    if (!body) return body.error();
    resp.body = std::move(*body);
    resp.content_type = image_type;
  } else {
    nlohmann::json manifest;
    manifest["grid"] = {
        {"rows", r.plan.rows}, {"columns", r.plan.columns}, {"cell_size", r.options.size}};
    manifest["quality"] = api::quality_json(r.options.quality);
    manifest["quality"]["samples_taken"] = r.images.samples;
    manifest["quality"]["std_error_rms"] = r.images.std_error_rms;
    manifest["options"] = {{"model", api::to_string(r.options.model)},
                           {"environment", r.options.environment},
                           {"environment_rotation", r.options.environment_rotation},
                           {"background", api::to_string(r.options.background)},
                           {"tonemap", api::to_string(r.options.tonemap)},
                           {"format", api::to_string(r.options.format)}};
    manifest["warnings"] = warnings_json(r.asset.warnings);
    nlohmann::json swatches = nlohmann::json::array();
    for (std::size_t i = 0; i < r.plan.swatches.size(); ++i) {
      const auto& s = r.plan.swatches[i];
      const auto& m = r.asset.materials[s.material];
      auto image = encode_swatch(r, i);
      if (!image) return image.error();
      nlohmann::json item = {
          {"row", s.row},
          {"column", s.column},
          {"material", {{"index", m.index}, {"name", m.name}}},
          {"ior", s.ior},
          {"ior_mode", s.ior == api::kInfiniteIorMode ? "infinite" : "finite"},
          {"f0", s.f0},
          {"warnings", warnings_json(s.warnings)},
          {"variant", i < r.images.job_variants.size() ? r.images.job_variants[i] : ""},
          {"transmission_truncated",
           i < r.images.truncation_max.size() ? r.images.truncation_max[i] : 0.0f},
          {"image", {{"media_type", image_type}, {"base64", api::base64_encode(*image)}}}};
      // Monte Carlo: what this swatch took (each stops on its own target) and its estimated
      // RMS relative standard error (0: one batch, no estimate).
      if (i < r.images.job_samples.size()) {
        item["samples_taken"] = r.images.job_samples[i];
        item["std_error"] = r.images.job_std_error[i];
      }
      swatches.push_back(std::move(item));
    }
    manifest["swatches"] = std::move(swatches);
    resp.body = manifest.dump();
    resp.content_type = "application/json";
  }
  resp.timings = r.timings;
  resp.timings.encode_ms = ms_since(t_encode);
  resp.stats.swatches = static_cast<int>(r.plan.swatches.size());
  resp.stats.preset = r.options.quality.preset;
  resp.stats.variants_compiled = r.images.variants_compiled;
  resp.stats.compile_ms = r.images.compile_ms;
  resp.stats.environment_hits = r.images.environment_hits;
  resp.stats.environment_misses = r.images.environment_misses;

  // Headers carry only values computed here (numbers, indices, stable codes).
  std::string iors, materials;
  for (int c = 0; c < r.plan.columns; ++c)
    iors += (c ? "," : "") + format_number(r.plan.swatches[c].ior);
  for (int row = 0; row < r.plan.rows; ++row)
    materials +=
        (row ? "," : "") +
        std::to_string(r.asset.materials[r.plan.swatches[row * r.plan.columns].material].index);
  resp.headers = {{"Swatch-Grid-Rows", std::to_string(r.plan.rows)},
                  {"Swatch-Grid-Columns", std::to_string(r.plan.columns)},
                  {"Swatch-Cell-Size", std::to_string(r.options.size)},
                  {"Swatch-Iors", iors},
                  {"Swatch-Materials", materials},
                  {"Swatch-Dispatches", std::to_string(r.images.dispatches)},
                  {"Swatch-Quality", r.options.quality.preset},
                  {"Swatch-Samples", std::to_string(r.images.samples)},
                  {"Swatch-Variants", std::to_string(r.images.variants.size())}};
  if (!resp.warnings.empty()) {
    std::string codes;
    std::set<std::string> seen;
    for (const auto& w : resp.warnings)
      if (seen.insert(w.code).second) codes += (codes.empty() ? "" : ", ") + w.code;
    resp.headers.push_back({"Swatch-Warnings", codes});
  }
  return resp;
}

namespace {

nlohmann::json words(const api::OptionSpec& o) {
  nlohmann::json out = nlohmann::json::array();
  for (const std::string_view w : o.choices) out.push_back(std::string(w));
  return out;
}

// Every limit of the table with its value here, and the size option's range.
nlohmann::json limits_json(const api::Limits& l) {
  nlohmann::json out = nlohmann::json::object();
  for (const api::LimitSpec& spec : api::kLimitTable) out[std::string(spec.key)] = spec.get(l);
  const api::OptionSpec& size = api::option("size");
  out["size"] = {
      {"min", size.range.min}, {"max", size.range.max}, {"default", api::default_integer("size")}};
  return out;
}

}  // namespace

nlohmann::json SwatchService::info() const {
  const auto d = renderer_.device_info();
  nlohmann::json envs = renderer_.builtin_environments();
  for (const auto& f : environment_file_names(config_.environment_dir)) envs.push_back(f);
  nlohmann::json backgrounds = words(api::option("background"));
  backgrounds.push_back("#rrggbb");
  nlohmann::json presets = nlohmann::json::array();
  for (const auto& q : api::quality_presets()) presets.push_back(api::quality_json(q));
  return {
      {"service", "swatchd"},
      {"device",
       {{"name", d.device_name},
        {"driver", d.driver_name},
        {"driver_info", d.driver_info},
        {"vulkan_api", d.api_version},
        {"shader_float64", d.shader_float64},
        {"max_workgroup_count_z", d.max_workgroup_count_z},
        {"max_storage_buffer_range", d.max_storage_buffer_range}}},
      {"limits", limits_json(config_.limits)},
      {"environments", envs},
      {"models", words(api::option("model"))},
      {"extensions",
       {{"rendered", api::rendered_extensions()},
        {"ignored_when_required", api::ignorable_required_extensions()}}},
      {"backgrounds", backgrounds},
      {"quality",
       {{"default", std::string(api::option("quality").default_value)}, {"presets", presets}}},
      {"tonemaps", words(api::option("tonemap"))},
      {"formats", words(api::option("format"))},
      {"layouts", words(api::option("layout"))},
  };
}

}  // namespace swatchd::server
