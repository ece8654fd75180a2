#include "server/cli_doc_tables.hpp"

#include <iostream>

#include "api/option_table.hpp"
#include "server/cli_config.hpp"
#include "server/cli_help.hpp"

namespace swatchd::cli {
namespace {

std::string code(std::string_view text) {
  return "`" + std::string(text) + "`";
}

// 67108864 -> "67108864 (64 MiB)" for a byte count of whole MiB.
std::string limit_value(const api::LimitSpec& l) {
  const std::uint64_t v = l.get(api::Limits{});
  std::string out = std::to_string(v);
  const bool bytes = l.key.size() > 6 && l.key.substr(l.key.size() - 6) == "_bytes";
  if (bytes && v >= (1u << 20) && v % (1u << 20) == 0)
    out += " (" + std::to_string(v >> 20) + " MiB)";
  return out;
}

}  // namespace

const std::vector<DocTable>& doc_tables() {
  static const std::vector<DocTable> tables = {
      {"options", markdown_options}, {"limits", markdown_limits}, {"env", markdown_env}};
  return tables;
}

std::string markdown_options() {
  std::string out = "| option | values | default |\n|---|---|---|\n";
  for (const api::OptionSpec& o : api::kOptionTable) {
    out += "| " + code(o.name) + " | " + option_summary(o, true) + " | " + option_default(o, true) +
           " |\n";
  }
  return out;
}

std::string markdown_limits() {
  std::string out = "| flag | environment | default | what |\n|---|---|---|---|\n";
  for (const api::LimitSpec& l : api::kLimitTable) {
    out += "| " + code("--" + std::string(l.flag)) + " | " + code(l.env) + " | " + limit_value(l) +
           " | " + std::string(l.help) + " |\n";
  }
  return out;
}

std::string markdown_env() {
  std::string out = "| environment | flag | default | what |\n|---|---|---|---|\n";
  const ServeConfig defaults;
  for (const ServeSetting& s : serve_settings()) {
    const std::string shown = s.show(defaults);
    out += "| " + code(s.env) + " | " + (s.flag.empty() ? "" : code("--" + std::string(s.flag))) +
           " | " + (shown.empty() ? std::string(s.unset) : shown) + " | " + std::string(s.help) +
           " |\n";
  }
  return out;
}

int run_doc_tables(const std::vector<std::string>& args) {
  if (args.empty()) {
    for (const DocTable& t : doc_tables()) {
      std::cout << "<!-- generated:" << t.name << " -->\n"
                << t.markdown() << "<!-- /generated:" << t.name << " -->\n\n";
    }
    return 0;
  }
  for (const DocTable& t : doc_tables()) {
    if (args.size() == 1 && args[0] == t.name) {
      std::cout << t.markdown();
      return 0;
    }
  }
  std::cerr << "usage: swatchd doc-tables [options|limits|env]\n";
  return 2;
}

}  // namespace swatchd::cli
