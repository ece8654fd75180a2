// Internal to the upload reader: which uris an upload may use (threat T1, docs/threats.md). Only
// base64 data: uris and plain relative paths that stay inside the upload pass; a relative uri is
// then looked up among the multipart parts, never on a disk.
#pragma once

#include <string>
#include <vector>

#include "api/gltf_upload.hpp"
#include "api/json_read.hpp"

namespace swatchd::api::upload {

struct UriInfo {
  bool is_data = false;
  std::string mime;                      // data: uris
  std::size_t payload_offset = 0;        // data: uris, where the base64 text starts
  std::vector<std::string> lookup_keys;  // relative uris: resource names to try, in order
};

// Accepts only data: (base64, an image/* or buffer media type) and relative paths that stay
// inside the upload; anything else is UnsafeUri naming the uri, its pointer and the rule.
Err check_uri(const std::string& uri, const std::string& pointer, bool for_image, UriInfo& out);

// The multipart part a checked relative uri names, or nullptr.
const std::string* find_resource(const Upload& upload, const UriInfo& info);

// A uri as it may appear in a detail: data: uris cut after their header.
std::string show_uri(const std::string& uri);

}  // namespace swatchd::api::upload
