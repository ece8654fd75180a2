#include "server/render_inputs.hpp"

#include <algorithm>
#include <cctype>
#include <set>
#include <system_error>

namespace swatchd::cli {
namespace {

namespace fs = std::filesystem;

bool is_gltf(const fs::path& p) {
  std::string ext = p.extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".glb" || ext == ".gltf";
}

// Letters, digits, '-' and '_' only; the folders below a folder argument joined by '_'.
std::string safe_stem(const fs::path& relative) {
  fs::path p = relative;
  p.replace_extension();
  std::string s;
  for (const auto& part : p) {
    if (!s.empty()) s += '_';
    s += part.string();
  }
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  return s.empty() ? "file" : s;
}

}  // namespace

std::vector<RenderInput> expand_inputs(const std::vector<std::string>& arguments) {
  std::vector<RenderInput> out;
  for (const std::string& a : arguments) {
    const fs::path arg(a);
    std::error_code ec;
    if (fs::is_directory(arg, ec)) {
      std::vector<fs::path> found;
      for (auto it = fs::recursive_directory_iterator(arg, ec);
           !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
        if (it->is_regular_file(ec) && is_gltf(it->path())) found.push_back(it->path());
      if (ec) {
        out.push_back({arg, safe_stem(arg.filename()), "cannot read the folder: " + ec.message()});
        continue;
      }
      std::sort(found.begin(), found.end());
      if (found.empty())
        out.push_back({arg, safe_stem(arg.filename()), "the folder holds no .glb or .gltf file"});
      for (const fs::path& p : found) out.push_back({p, safe_stem(p.lexically_relative(arg)), ""});
    } else if (fs::is_regular_file(arg, ec)) {
      out.push_back({arg, safe_stem(arg.filename()), ""});
    } else {
      out.push_back({arg, safe_stem(arg.filename()), "no such file or folder"});
    }
  }
  // Two inputs with one stem (a/chair.glb, b/chair.glb): the later ones get _2, _3, ...
  std::set<std::string> used;
  for (RenderInput& in : out) {
    std::string stem = in.stem;
    for (int n = 2; !used.insert(stem).second; ++n) stem = in.stem + "_" + std::to_string(n);
    in.stem = stem;
  }
  return out;
}

}  // namespace swatchd::cli
