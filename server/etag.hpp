// If-None-Match against an entity tag, the one matcher of every route that answers 304 (the
// result cache's swatches and the upload page's files).
#pragma once

#include <string_view>

namespace swatchd::server {

// RFC 9110 13.1.2 (weak comparison): "*", or a comma list naming `etag` (W/ ignored on both).
bool if_none_match_matches(std::string_view header, std::string_view etag);

}  // namespace swatchd::server
