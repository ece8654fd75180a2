// Internal to the upload reader: what each glTF extension means to a swatch. An extension is
// drawn (it changes the look and the renderer renders it), ignorable (it only concerns what a
// swatch never reads: meshes, lights, animation, metadata), or neither; extensionsRequired may
// name the first two, anything else is refused (glTF 2.0 section 3.12). docs/upload.md has the
// lists; GET /v1/info shows them (rendered_extensions, ignorable_required_extensions).
#pragma once

#include <string_view>

#include "api/error.hpp"
#include "api/extension_names.hpp"
#include "api/json_read.hpp"

namespace swatchd::api::upload {

// Does the swatch draw this extension?
bool is_drawn_extension(std::string_view name);

// extensionsRequired (an array of strings, or nullptr): drawn names pass, ignorable ones add a
// required_extension_ignored warning saying why, anything else is UnsupportedExtension.
Err check_required_extensions(const json* required, Warnings& warnings);

}  // namespace swatchd::api::upload
