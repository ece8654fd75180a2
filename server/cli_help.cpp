#include "server/cli_help.hpp"

#include <cstdint>
#include <sstream>

#include "server/cli_config.hpp"

namespace swatchd::cli {
namespace {

// "  --flag VALUE" padded to a column, then the text.
std::string line(const std::string& left, const std::string& text) {
  constexpr std::size_t kColumn = 24;
  std::string out = "  " + left;
  out += out.size() < kColumn ? std::string(kColumn - out.size(), ' ') : std::string(" ");
  return out + text + "\n";
}

std::string value_name(const api::OptionSpec& o) {
  switch (o.kind) {
    case api::OptionKind::Choice:
      return o.values.empty() ? option_values(o, false) : "WORD";
    case api::OptionKind::Integer:
      return "N";
    case api::OptionKind::List:
      return "LIST";
    case api::OptionKind::Name:
      return "NAME";
    case api::OptionKind::Number:
      return "X";
  }
  return "X";
}

std::string limits_help() {
  std::ostringstream ss;
  const api::Limits defaults;
  for (const api::LimitSpec& l : api::kLimitTable) {
    ss << "  --" << l.flag << " N  (" << l.env << ", default " << l.get(defaults) << "): " << l.help
       << "\n";
  }
  return ss.str();
}

}  // namespace

std::string plain(std::string_view text) {
  std::string out;
  for (char c : text) {
    if (c != '`') out += c;
  }
  return out;
}

std::string option_values(const api::OptionSpec& o, bool markdown) {
  const std::string tick = markdown ? "`" : "";
  std::string out;
  switch (o.kind) {
    case api::OptionKind::Choice:
      for (const std::string_view w : o.choices) {
        if (!out.empty()) out += markdown ? ", " : "|";
        out += tick + std::string(w) + tick;
      }
      if (!o.values.empty()) out += (markdown ? ", " : "|") + std::string(o.values);
      break;
    case api::OptionKind::Integer:
    case api::OptionKind::Number:
      out = std::to_string(o.range.min) + ".." + std::to_string(o.range.max);
      break;
    case api::OptionKind::List:
    case api::OptionKind::Name:
      out = std::string(o.values);
      break;
  }
  return markdown ? out : plain(out);
}

std::string option_summary(const api::OptionSpec& o, bool markdown, bool words_shown) {
  const std::string help = markdown ? std::string(o.help) : plain(o.help);
  if (words_shown && o.kind == api::OptionKind::Choice && o.values.empty()) return help;
  return help + ": " + option_values(o, markdown);
}

std::string option_default(const api::OptionSpec& o, bool markdown) {
  if (o.default_value.empty() && !o.unset.empty()) return std::string(o.unset);
  if (o.default_value.empty()) return o.knob ? "per preset" : "all";
  if (o.kind == api::OptionKind::Integer || o.kind == api::OptionKind::Number || !markdown)
    return std::string(o.default_value);
  return "`" + std::string(o.default_value) + "`";
}

std::string usage() {
  return "usage: swatchd serve [options]      run the HTTP service\n"
         "       swatchd render FILE... [options]  render swatches to files, no HTTP\n"
         "       swatchd health [--port P]       exit 0 when GET /readyz answers 200\n"
         "       swatchd seed DIR                fill DIR for SWATCHD_SEED_DIR\n"
         "       swatchd doc-tables [options|limits|env]  the README's tables, as Markdown\n"
         "       swatchd COMMAND --help\n";
}

std::string serve_help() {
  std::string out = "usage: swatchd serve [options] [limits]\n";
  const ServeConfig defaults;
  for (const ServeSetting& s : serve_settings()) {
    const std::string shown = s.show(defaults);
    const std::string def = shown.empty() ? std::string(s.unset) : shown;
    const std::string left = s.flag.empty()
                                 ? std::string(s.env)
                                 : "--" + std::string(s.flag) + " " + std::string(s.value_name);
    const std::string env = s.flag.empty() ? "" : std::string(s.env) + ", ";
    out += line(left, plain(s.help) + " (" + env + "default " + def + ")");
  }
  return out + "Limits:\n" + limits_help();
}

std::string render_help() {
  std::string out =
      "usage: swatchd render FILE.glb|FILE.gltf|DIR... [options]\n"
      "Renders every file (a folder: its .glb and .gltf files, recursively) and writes one image\n"
      "per material x IOR, <file>_m<material>_ior<value>.<fmt> (or with --sheet one\n"
      "<file>_sheet.<fmt> per file) and manifest.json into --out.\n"
      "Exit: 0 all rendered; 1 warnings under --strict (all still rendered); 2 some input was bad\n"
      "(the rest rendered, all listed in the manifest); 3 a render or a write failed.\n";
  for (const RenderFlag& f : render_flags()) {
    const std::string value = f.value_name.empty() ? "" : " " + std::string(f.value_name);
    out += line("--" + std::string(f.flag) + value, std::string(f.help));
  }
  out +=
      "Options, as the query parameters of POST /v1/swatches (GET /v1/info lists the presets):\n";
  for (const api::OptionSpec& o : api::kOptionTable) {
    if (o.cli == api::CliForm::None) continue;
    const std::string flag = "--" + std::string(o.name);
    if (o.cli == api::CliForm::Switch) {
      out += line(flag, plain(o.help));
      continue;
    }
    out += line(flag + " " + value_name(o),
                option_summary(o, false, true) + " (default " + option_default(o, false) + ")");
  }
  return out + "Limits:\n" + limits_help();
}

}  // namespace swatchd::cli
