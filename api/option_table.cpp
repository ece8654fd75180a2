#include "api/option_table.hpp"

namespace swatchd::api {

std::string choice_list(const OptionSpec& o) {
  std::string out;
  for (const std::string_view word : o.choices) {
    if (!out.empty()) out += ", ";
    out += word;
  }
  return out;
}

}  // namespace swatchd::api
