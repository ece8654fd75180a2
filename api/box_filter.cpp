#include "api/box_filter.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace swatchd::api {

std::vector<BoxTaps> box_taps(int n, int m) {
  std::vector<BoxTaps> out(std::size_t(std::max(m, 0)));
  const double ratio = double(n) / double(m);
  for (int i = 0; i < m; ++i) {
    const double a = i * ratio, b = (i + 1) * ratio;
    const int j0 = int(std::floor(a));
    const int j1 = std::min(n, int(std::ceil(b)));
    BoxTaps& t = out[std::size_t(i)];
    t.first = j0;
    for (int j = j0; j < j1; ++j) {
      const double overlap = std::min(b, double(j + 1)) - std::max(a, double(j));
      t.w.push_back(float(std::max(overlap, 0.0) / ratio));
    }
  }
  return out;
}

}  // namespace swatchd::api
