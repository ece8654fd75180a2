// `swatchd doc-tables`: the README's options, limits and environment tables as Markdown,
// generated from the same tables as the parser and the --help texts. The README holds each
// between <!-- generated:NAME --> and <!-- /generated:NAME --> (tests/server/readme_tables_test).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace swatchd::cli {

struct DocTable {
  std::string_view name;  // "options", "limits", "env": the README's marker
  std::string (*markdown)();
};
const std::vector<DocTable>& doc_tables();

std::string markdown_options();
std::string markdown_limits();
std::string markdown_env();

// The command: no argument prints every table between its markers; a name prints that table.
int run_doc_tables(const std::vector<std::string>& args);

}  // namespace swatchd::cli
