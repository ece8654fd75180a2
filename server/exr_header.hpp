// The OpenEXR header, checked before OpenEXR reads it.
//
// OpenEXR 3.1 trusts the file: it allocates an unknown attribute's declared size before reading
// its value, reads a known type's value by the type's own layout whatever size the attribute
// declares, and sizes its offset tables from the data window. A few hundred hostile bytes can
// therefore make it allocate gigabytes (docs/fuzzing.md, findings 2 and 4). This walk reads the
// header the way OpenEXR will, and refuses any file on which the two would disagree or where
// OpenEXR would allocate more than the file or the limits justify.
#pragma once

#include <optional>
#include <string>

namespace swatchd::server {

// What is wrong with the OpenEXR header at the start of `bytes` (the magic already checked), or
// nothing. Only single-part, non-deep images are accepted, and a data window of at most
// `max_side` pixels a side.
std::optional<std::string> exr_header_problem(const std::string& bytes, int max_side);

}  // namespace swatchd::server
