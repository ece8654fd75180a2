// The README's generated tables are what `swatchd doc-tables NAME` prints: each block between
// <!-- generated:NAME --> and <!-- /generated:NAME --> equals the binary's output. To refresh
// them, paste `build/swatchd doc-tables` into the README (the blocks only).
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "api/option_table.hpp"
#include "server/cli_doc_tables.hpp"
#include "tests/support/build_paths.hpp"
#include "tests/support/test_env.hpp"

namespace {

std::string run(const std::string& command) {
  std::string out;
  FILE* p = ::popen(command.c_str(), "r");
  if (p == nullptr) return out;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  ::pclose(p);
  return out;
}

// The text between the block's markers, without the newline after the opening one; nullopt-like
// "<missing>" when the README lacks them.
std::string readme_block(const std::string& readme, const std::string& name) {
  const std::string open = "<!-- generated:" + name + " -->\n";
  const std::string close = "<!-- /generated:" + name + " -->";
  const auto a = readme.find(open);
  const auto b = readme.find(close);
  if (a == std::string::npos || b == std::string::npos || b < a) return "<missing>";
  return readme.substr(a + open.size(), b - a - open.size());
}

TEST(ReadmeTables, EveryBlockIsWhatTheBinaryPrints) {
  const std::string readme =
      swatchd::test::read_file(std::string(swatchd::test::source_dir()) + "/README.md");
  ASSERT_FALSE(readme.empty());
  for (const auto& table : swatchd::cli::doc_tables()) {
    const std::string name(table.name);
    const std::string printed =
        run(std::string(swatchd::test::swatchd_binary()) + " doc-tables " + name);
    EXPECT_EQ(printed, table.markdown()) << name;
    EXPECT_EQ(readme_block(readme, name), printed)
        << "README.md's " << name << " table is stale: replace the block with the output of "
        << "`swatchd doc-tables " << name << "`";
  }
}

TEST(ReadmeTables, EveryOptionAndLimitHasARow) {
  const std::string options = swatchd::cli::markdown_options();
  const std::string limits = swatchd::cli::markdown_limits();
  for (const auto& o : swatchd::api::kOptionTable)
    EXPECT_NE(options.find("| `" + std::string(o.name) + "` |"), std::string::npos) << o.name;
  for (const auto& l : swatchd::api::kLimitTable)
    EXPECT_NE(limits.find("`" + std::string(l.env) + "`"), std::string::npos) << l.env;
}

}  // namespace
