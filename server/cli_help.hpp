// The --help texts of the commands, generated from the tables: the request options
// (api::kOptionTable), the limits (api::kLimitTable) and the settings of serve and render
// (server/cli_config.hpp). The option helpers also write the README's tables (cli_doc_tables).
#pragma once

#include <string>

#include "api/option_table.hpp"

namespace swatchd::cli {

std::string usage();
std::string serve_help();
std::string render_help();

// What an option takes: its words ("png|exr" or, for Markdown, "`png`, `exr`"), its range
// ("16..2048") or its rule (the table's `values`).
std::string option_values(const api::OptionSpec& o, bool markdown);
// Its default: the table's, "per preset" for a knob without one, "all" for an empty list.
std::string option_default(const api::OptionSpec& o, bool markdown);
// "<help>: <values>" ("pixels per swatch edge: 16..2048"), or the help alone when the values are
// only the words and `words_shown` (the flag's value name lists them already).
std::string option_summary(const api::OptionSpec& o, bool markdown, bool words_shown = false);
// A table text without its Markdown backticks, for a terminal.
std::string plain(std::string_view text);

}  // namespace swatchd::cli
