// The command line alone: flags and SWATCHD_* variables -> configuration, or the exit to take.
#include <map>
#include <string>
#include <variant>
#include <vector>

#include <gtest/gtest.h>

#include "api/option_table.hpp"
#include "server/cli_config.hpp"
#include "server/cli_help.hpp"

namespace {

using namespace swatchd;

cli::EnvLookup fake_env(std::map<std::string, std::string> vars) {
  return [vars = std::move(vars)](const char* name) -> const char* {
    auto it = vars.find(name);
    return it == vars.end() ? nullptr : it->second.c_str();
  };
}

const cli::EnvLookup kNoEnv = fake_env({});

template <class Config>
cli::Exit exit_of(const std::variant<Config, cli::Exit>& r) {
  EXPECT_TRUE(std::holds_alternative<cli::Exit>(r));
  return std::get<cli::Exit>(r);
}

TEST(CliServe, EnvironmentSetsLimitsAndAddressAndFlagsOverrideIt) {
  auto r = cli::parse_serve({"--max-body-bytes", "200", "--port", "9000"},
                            fake_env({{"SWATCHD_MAX_BODY_BYTES", "100"},
                                      {"SWATCHD_MAX_PARTS", "7"},
                                      {"SWATCHD_HOST", "0.0.0.0"},
                                      {"SWATCHD_PORT", "8081"},
                                      {"SWATCHD_VK_DEVICE", "llvmpipe"}}));
  ASSERT_TRUE(std::holds_alternative<cli::ServeConfig>(r));
  const auto& c = std::get<cli::ServeConfig>(r);
  EXPECT_EQ(c.service.limits.max_body_bytes, 200u);
  EXPECT_EQ(c.service.limits.max_multipart_parts, 7);
  EXPECT_EQ(c.http.host, "0.0.0.0");
  EXPECT_EQ(c.http.port, 9000);
  EXPECT_EQ(c.renderer.device_substring, "llvmpipe");
}

TEST(CliServe, RenderGateFlagsSetTheHttpConfig) {
  auto r = cli::parse_serve({"--max-concurrent", "0", "--max-queued", "3"}, kNoEnv);
  ASSERT_TRUE(std::holds_alternative<cli::ServeConfig>(r));
  const auto& c = std::get<cli::ServeConfig>(r);
  EXPECT_EQ(c.http.max_concurrent_renders, 1);  // at least one render runs
  EXPECT_EQ(c.http.max_queued, 3);
}

TEST(CliServe, RenderStackFlagsAndVariablesSetWorkersDeadlinesAndTheDrainGrace) {
  auto r = cli::parse_serve({"--workers", "3", "--render-deadline-ms", "5000", "--drain-grace-ms",
                             "250", "--batch-window-us", "0"},
                            fake_env({{"SWATCHD_WORKERS", "9"},
                                      {"SWATCHD_WORKER_MEMORY_MB", "512"},
                                      {"SWATCHD_RENDER_BUDGET_MS", "70000"},
                                      {"SWATCHD_MAX_BATCH", "16"}}));
  ASSERT_TRUE(std::holds_alternative<cli::ServeConfig>(r));
  const auto& c = std::get<cli::ServeConfig>(r);
  EXPECT_EQ(c.stack.workers, 3);  // the flag wins over SWATCHD_WORKERS
  EXPECT_EQ(c.stack.worker_memory_mb, 512u);
  EXPECT_EQ(c.stack.render_deadline.count(), 5000);
  EXPECT_EQ(c.stack.render_budget_ms, 70000u);
  EXPECT_EQ(c.stack.batch_window.count(), 0);
  EXPECT_EQ(c.stack.max_batch, 16);
  EXPECT_EQ(c.drain_grace.count(), 250);
  const cli::Exit e = exit_of(cli::parse_serve({}, fake_env({{"SWATCHD_DRAIN_GRACE_MS", "30s"}})));
  EXPECT_EQ(e.code, 2);
  EXPECT_NE(e.err.find("SWATCHD_DRAIN_GRACE_MS=30s"), std::string::npos) << e.err;
}

TEST(CliServe, FlagsOverrideTheDefaultsTheCpuQuotaChose) {
  cli::ServeConfig quota;
  quota.http.max_concurrent_renders = 3;
  quota.http.max_queued = 12;
  auto r = cli::parse_serve({"--max-queued", "2"}, kNoEnv, quota);
  ASSERT_TRUE(std::holds_alternative<cli::ServeConfig>(r));
  EXPECT_EQ(std::get<cli::ServeConfig>(r).http.max_concurrent_renders, 3);
  EXPECT_EQ(std::get<cli::ServeConfig>(r).http.max_queued, 2);
}

TEST(CliServe, LimitVariableThatIsNotAWholeNumberExits2NamingIt) {
  const cli::Exit e = exit_of(cli::parse_serve({}, fake_env({{"SWATCHD_MAX_SWATCHES", "12x"}})));
  EXPECT_EQ(e.code, 2);
  EXPECT_NE(e.err.find("SWATCHD_MAX_SWATCHES=12x"), std::string::npos) << e.err;
}

TEST(CliServe, BadFlagValueExits2WithTheHelp) {
  const cli::Exit e = exit_of(cli::parse_serve({"--port", "http"}, kNoEnv));
  EXPECT_EQ(e.code, 2);
  EXPECT_NE(e.err.find("--port http"), std::string::npos) << e.err;
  EXPECT_NE(e.err.find("usage: swatchd serve"), std::string::npos) << e.err;
}

TEST(CliServe, HelpExits0AndListsEveryLimit) {
  const cli::Exit e = exit_of(cli::parse_serve({"--help"}, kNoEnv));
  EXPECT_EQ(e.code, 0);
  EXPECT_TRUE(e.err.empty());
  for (const char* name : {"--max-body-bytes", "SWATCHD_MAX_ENVIRONMENT_SIDE", "--host"})
    EXPECT_NE(e.out.find(name), std::string::npos) << name;
}

TEST(CliServe, EverySettingHasAVariableAndItsFlagWinsOverIt) {
  auto r =
      cli::parse_serve({"--max-concurrent", "2"}, fake_env({{"SWATCHD_MAX_CONCURRENT", "4"},
                                                            {"SWATCHD_MAX_QUEUED", "5"},
                                                            {"SWATCHD_ENV_DIR", "/srv/hdri"}}));
  ASSERT_TRUE(std::holds_alternative<cli::ServeConfig>(r));
  const auto& c = std::get<cli::ServeConfig>(r);
  EXPECT_EQ(c.http.max_concurrent_renders, 2);
  EXPECT_EQ(c.http.max_queued, 5);
  EXPECT_EQ(c.service.environment_dir, "/srv/hdri");
  const std::string help = cli::serve_help();
  for (const auto& s : cli::serve_settings()) {
    EXPECT_NE(help.find(std::string(s.env)), std::string::npos) << s.env;
    if (!s.flag.empty()) {
      EXPECT_NE(help.find("--" + std::string(s.flag)), std::string::npos) << s.flag;
    }
  }
}

TEST(CliServe, SettingVariableThatDoesNotParseExits2NamingIt) {
  const cli::Exit e = exit_of(cli::parse_serve({}, fake_env({{"SWATCHD_PORT", "eighty"}})));
  EXPECT_EQ(e.code, 2);
  EXPECT_NE(e.err.find("SWATCHD_PORT=eighty"), std::string::npos) << e.err;
}

TEST(CliServe, AccessLogIsOnByDefaultAndTakesOnlyOnOrOff) {
  auto on = cli::parse_serve({}, kNoEnv);
  ASSERT_TRUE(std::holds_alternative<cli::ServeConfig>(on));
  EXPECT_TRUE(std::get<cli::ServeConfig>(on).http.access_log);
  auto off = cli::parse_serve({}, fake_env({{"SWATCHD_ACCESS_LOG", "off"}}));
  ASSERT_TRUE(std::holds_alternative<cli::ServeConfig>(off));
  EXPECT_FALSE(std::get<cli::ServeConfig>(off).http.access_log);
  auto flag = cli::parse_serve({"--access-log", "on"}, fake_env({{"SWATCHD_ACCESS_LOG", "off"}}));
  ASSERT_TRUE(std::holds_alternative<cli::ServeConfig>(flag));
  EXPECT_TRUE(std::get<cli::ServeConfig>(flag).http.access_log);
  const cli::Exit e = exit_of(cli::parse_serve({}, fake_env({{"SWATCHD_ACCESS_LOG", "yes"}})));
  EXPECT_EQ(e.code, 2);
  EXPECT_NE(e.err.find("SWATCHD_ACCESS_LOG=yes"), std::string::npos) << e.err;
  const cli::Exit f = exit_of(cli::parse_serve({"--access-log", "1"}, kNoEnv));
  EXPECT_EQ(f.code, 2);
  EXPECT_NE(f.err.find("--access-log 1"), std::string::npos) << f.err;
}

TEST(CliRender, EveryTableOptionIsAFlagWithItsDefaultInTheHelp) {
  const std::string help = cli::render_help();
  for (const auto& o : api::kOptionTable) {
    const std::string flag = "--" + std::string(o.name);
    if (o.cli == api::CliForm::None) {
      EXPECT_EQ(help.find(flag + " "), std::string::npos) << flag;
      const cli::Exit e = exit_of(cli::parse_render({"a.gltf", flag, "x"}, kNoEnv));
      EXPECT_EQ(e.code, 2) << flag;
      continue;
    }
    EXPECT_NE(help.find(flag), std::string::npos) << flag;
    std::vector<std::string> args = {"a.gltf", flag};
    if (o.cli == api::CliForm::Value) args.push_back("v");
    auto r = cli::parse_render(args, kNoEnv);
    ASSERT_TRUE(std::holds_alternative<cli::RenderConfig>(r)) << flag;
    const auto& params = std::get<cli::RenderConfig>(r).params;
    ASSERT_EQ(params.size(), 1u) << flag;
    EXPECT_EQ(params[0].first, o.name);
  }
  EXPECT_NE(help.find("(default 256)"), std::string::npos) << help;
}

TEST(CliRender, CollectsFilesOptionsAndOutputFolder) {
  auto r = cli::parse_render(
      {"a.gltf", "--size", "64", "--strict", "b.glb", "--out", "previews", "--ior", "1,1.5"},
      kNoEnv);
  ASSERT_TRUE(std::holds_alternative<cli::RenderConfig>(r));
  const auto& c = std::get<cli::RenderConfig>(r);
  EXPECT_EQ(c.files, (std::vector<std::string>{"a.gltf", "b.glb"}));
  EXPECT_EQ(c.params, (api::Params{{"size", "64"}, {"strict", "true"}, {"ior", "1,1.5"}}));
  EXPECT_EQ(c.out_dir, "previews");
}

TEST(CliRender, SheetJobsAndNoProgressFlags) {
  auto r = cli::parse_render({"dir", "--sheet", "--jobs", "4", "--no-progress"}, kNoEnv);
  ASSERT_TRUE(std::holds_alternative<cli::RenderConfig>(r));
  const auto& c = std::get<cli::RenderConfig>(r);
  EXPECT_EQ(c.files, (std::vector<std::string>{"dir"}));
  EXPECT_TRUE(c.sheet);
  EXPECT_EQ(c.jobs, 4);
  EXPECT_FALSE(c.progress_bar);
  EXPECT_TRUE(c.params.empty());
  for (const char* bad : {"0", "65", "two", "3x"}) {
    const cli::Exit e = exit_of(cli::parse_render({"dir", "--jobs", bad}, kNoEnv));
    EXPECT_EQ(e.code, 2) << bad;
    EXPECT_NE(e.err.find("--jobs"), std::string::npos) << e.err;
  }
}

TEST(CliRender, LimitFlagWithoutAWholeNumberExits2) {
  const cli::Exit e = exit_of(cli::parse_render({"a.gltf", "--max-materials", "many"}, kNoEnv));
  EXPECT_EQ(e.code, 2);
  EXPECT_NE(e.err.find("--max-materials needs a whole number"), std::string::npos) << e.err;
}

TEST(CliRender, UnknownFlagExits2) {
  const cli::Exit e = exit_of(cli::parse_render({"a.gltf", "--colour", "red"}, kNoEnv));
  EXPECT_EQ(e.code, 2);
  EXPECT_NE(e.err.find("unknown option --colour"), std::string::npos) << e.err;
}

TEST(CliRender, OptionWithoutValueExits2) {
  const cli::Exit e = exit_of(cli::parse_render({"a.gltf", "--size"}, kNoEnv));
  EXPECT_EQ(e.code, 2);
  EXPECT_NE(e.err.find("--size needs a value"), std::string::npos) << e.err;
}

TEST(CliRender, NoFileExits2WithTheHelp) {
  const cli::Exit e = exit_of(cli::parse_render({"--size", "64"}, kNoEnv));
  EXPECT_EQ(e.code, 2);
  EXPECT_NE(e.err.find("usage: swatchd render"), std::string::npos) << e.err;
}

}  // namespace

namespace {

// The pool puts each worker's effective resident cap in SWATCHD_WORKER_MEMORY_MB; the worker's
// renderer keeps at most a quarter of it in idle device buffers.
TEST(CliWorker, AWorkersMemoryCapBoundsTheBuffersItKeepsIdle) {
  EXPECT_EQ(cli::renderer_from_environment(kNoEnv).max_idle_buffer_bytes,
            compute::kDefaultIdleBufferBytes);
  EXPECT_EQ(cli::renderer_from_environment(fake_env({{"SWATCHD_WORKER_MEMORY_MB", "128"}}))
                .max_idle_buffer_bytes,
            std::size_t(32) << 20);
  EXPECT_EQ(cli::renderer_from_environment(fake_env({{"SWATCHD_WORKER_MEMORY_MB", "0"}}))
                .max_idle_buffer_bytes,
            compute::kDefaultIdleBufferBytes);  // 0: no cap
  EXPECT_EQ(cli::renderer_from_environment(fake_env({{"SWATCHD_WORKER_MEMORY_MB", "4096"}}))
                .max_idle_buffer_bytes,
            compute::kDefaultIdleBufferBytes);  // a quarter would be more than the default
  EXPECT_EQ(compute::idle_buffer_bytes_for(~std::uint64_t(0)), compute::kDefaultIdleBufferBytes);
}

}  // namespace
