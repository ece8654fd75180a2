// Exact-area box filter weights for resampling one axis of an image from n to m samples
// (m <= n): each destination sample averages the source samples it overlaps, weighted by the
// overlap. Shared by the upload-time texture downscale (server/texture_decode.cpp) and the mip
// chains (compute/textures.cpp).
#pragma once

#include <vector>

namespace swatchd::api {

// One destination sample: the first source sample it overlaps and the weights from there on.
struct BoxTaps {
  int first = 0;
  std::vector<float> w;
};

std::vector<BoxTaps> box_taps(int n, int m);

}  // namespace swatchd::api
