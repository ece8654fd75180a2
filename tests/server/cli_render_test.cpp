// `swatchd render` as CI runs it: the built binary over generated files and folders (lavapipe),
// its outputs, manifest.json and exit codes (0 rendered, 1 warnings under --strict, 2 bad input
// with the rest still rendered, and a bad flag refused before anything renders).
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/build_paths.hpp"
#include "tests/support/gltf_fixtures.hpp"

namespace {

namespace fs = std::filesystem;
namespace fx = swatchd::test;
using nlohmann::json;

// A fresh folder under the test's temporary directory, removed at the end.
class TempDir {
 public:
  explicit TempDir(const std::string& name)
      : path_(fs::temp_directory_path() /
              ("swatchd_cli_render_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void write(const fs::path& p, const std::string& bytes) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << bytes;
}

std::string two_materials_glb() {
  fx::GltfBuilder b;
  b.material("red").base_color(1, 0, 0, 1);
  b.material("blue").base_color(0, 0, 1, 1);
  return b.glb();
}

std::string warning_gltf() {  // a required extension a swatch ignores: a warning
  fx::GltfBuilder b;
  b.material("green").base_color(0, 1, 0, 1);
  b.require_extension("KHR_mesh_quantization");
  return b.gltf_json();
}

struct CliRun {
  int code = -1;
  std::string out;  // stdout and stderr
};

CliRun run(const std::string& args) {
  const std::string cmd = std::string(swatchd::test::swatchd_binary()) + " render " + args +
                          " --size 16 --quality draft --no-progress 2>&1";
  CliRun r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) r.out.append(buf, n);
  const int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

json manifest(const fs::path& out) {
  std::ifstream in(out / "manifest.json");
  return json::parse(in, nullptr, false);
}

TEST(CliRender, AFolderRendersEveryFileOneImagePerSwatchWithAManifest) {
  TempDir d("folder");
  write(d.path() / "in" / "a.glb", two_materials_glb());
  write(d.path() / "in" / "sub" / "a.glb", two_materials_glb());  // same name, other folder
  write(d.path() / "in" / "notes.txt", "not a model");
  const fs::path out = d.path() / "out";
  const CliRun r = run((d.path() / "in").string() + " --ior 1.5,2 --jobs 2 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("[2/2]"), std::string::npos) << "plain progress lines: " << r.out;
  const json m = manifest(out);
  ASSERT_TRUE(m.is_object());
  ASSERT_EQ(m["files"].size(), 2u) << m.dump(2);
  EXPECT_EQ(m["summary"]["rendered"], 2);
  for (const json& f : m["files"]) {
    EXPECT_EQ(f["status"], "rendered");
    ASSERT_EQ(f["swatches"].size(), 4u);  // 2 materials x 2 IORs
    for (const json& s : f["swatches"]) {
      const fs::path p = s["path"].get<std::string>();
      EXPECT_TRUE(fs::exists(p)) << p;
      EXPECT_EQ(p.extension(), ".png");
      EXPECT_TRUE(s["material"].contains("name"));
      EXPECT_TRUE(s["ior"] == 1.5 || s["ior"] == 2.0) << s.dump();
      EXPECT_GT(s["f0"].get<double>(), 0.0);
      EXPECT_TRUE(s["warnings"].is_array());
    }
  }
  EXPECT_TRUE(fs::exists(out / "a_m0_ior1.5.png"));
  EXPECT_TRUE(fs::exists(out / "sub_a_m1_ior2.png"));
  EXPECT_FALSE(fs::exists(out / "a_sheet.png")) << "no sheet without --sheet";
}

TEST(CliRender, FilesInFlightShareDispatches) {
  TempDir d("batches");
  for (int i = 0; i < 6; ++i)
    write(d.path() / ("m" + std::to_string(i) + ".glb"), two_materials_glb());
  const fs::path out = d.path() / "out";
  const CliRun r = run(d.path().string() + " --jobs 6 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const json m = manifest(out);
  EXPECT_EQ(m["summary"]["rendered"], 6);
  // The first file renders at once; the others queue behind it and are merged.
  EXPECT_LT(m["summary"]["dispatches"].get<int>(), 6) << m["summary"].dump();
  EXPECT_GT(m["summary"]["coalesced"].get<int>(), 0) << m["summary"].dump();
}

TEST(CliRender, SheetWritesOneImagePerFileInTheFormat) {
  TempDir d("sheet");
  write(d.path() / "a.glb", two_materials_glb());
  write(d.path() / "b.gltf", warning_gltf());
  const fs::path out = d.path() / "out";
  const CliRun r = run((d.path() / "a.glb").string() + " " + (d.path() / "b.gltf").string() +
                       " --sheet --format webp --out " + out.string());
  ASSERT_EQ(r.code, 0) << "warnings without --strict do not fail: " << r.out;
  EXPECT_TRUE(fs::exists(out / "a_sheet.webp"));
  EXPECT_TRUE(fs::exists(out / "b_sheet.webp"));
  EXPECT_FALSE(fs::exists(out / "a_m0_ior1.5.webp"));
  const json m = manifest(out);
  EXPECT_EQ(m["files"][0]["sheet"], (out / "a_sheet.webp").string());
  EXPECT_EQ(m["files"][0]["swatches"][1]["path"], (out / "a_sheet.webp").string());
  EXPECT_EQ(m["files"][1]["warnings"][0]["code"], "required_extension_ignored");
  EXPECT_NE(r.out.find("required_extension_ignored"), std::string::npos) << r.out;
}

TEST(CliRender, WarningsUnderStrictExitOneWithEverythingRendered) {
  TempDir d("strict");
  write(d.path() / "a.glb", two_materials_glb());
  write(d.path() / "b.gltf", warning_gltf());
  const fs::path out = d.path() / "out";
  const CliRun r = run(d.path().string() + " --strict --out " + out.string());
  EXPECT_EQ(r.code, 1) << r.out;
  const json m = manifest(out);
  EXPECT_EQ(m["summary"]["rendered"], 2) << m.dump(2);
  EXPECT_EQ(m["summary"]["warnings"], 1);
}

TEST(CliRender, ABadFileExitsTwoAndTheRestStillRenders) {
  TempDir d("bad");
  write(d.path() / "good.glb", two_materials_glb());
  write(d.path() / "broken.gltf", "{\"asset\":");
  const fs::path out = d.path() / "out";
  const CliRun r =
      run(d.path().string() + " " + (d.path() / "missing.glb").string() + " --out " + out.string());
  EXPECT_EQ(r.code, 2) << r.out;
  const json m = manifest(out);
  ASSERT_EQ(m["files"].size(), 3u) << m.dump(2);
  // In path order: the folder's broken.gltf, good.glb, then the missing argument.
  EXPECT_EQ(m["files"][0]["status"], "bad_input");
  EXPECT_FALSE(m["files"][0]["error"]["detail"].get<std::string>().empty());
  EXPECT_EQ(m["files"][1]["status"], "rendered");
  EXPECT_EQ(m["files"][2]["status"], "bad_input");
  EXPECT_EQ(m["files"][2]["error"]["detail"], "no such file or folder");
  EXPECT_TRUE(fs::exists(out / "good_m0_ior1.5.png"));
  EXPECT_NE(r.out.find("broken.gltf"), std::string::npos) << r.out;
}

TEST(CliRender, ABadOptionIsRefusedBeforeAnythingRenders) {
  TempDir d("option");
  write(d.path() / "a.glb", two_materials_glb());
  const fs::path out = d.path() / "out";
  const CliRun r = run((d.path() / "a.glb").string() + " --ior 0.5 --out " + out.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("ior"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out / "manifest.json"));
  const CliRun jobs = run((d.path() / "a.glb").string() + " --jobs 0 --out " + out.string());
  EXPECT_EQ(jobs.code, 2) << jobs.out;
}

}  // namespace
