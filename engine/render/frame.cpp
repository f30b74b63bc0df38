#include "engine/render/frame.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/core/error.h"

namespace skytopia::render {

std::vector<uint8_t> resize_area(const Frame& f, int size) {
  SKY_DEMAND(f.width >= size && f.height >= size);
  std::vector<uint8_t> out(static_cast<size_t>(size) * size * 3);
  for (int v = 0; v < size; ++v) {
    const int y0 = v * f.height / size, y1 = (v + 1) * f.height / size;
    for (int u = 0; u < size; ++u) {
      const int x0 = u * f.width / size, x1 = (u + 1) * f.width / size;
      int sum[3] = {0, 0, 0};
      for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x)
          for (int c = 0; c < 3; ++c)
            sum[c] += f.rgb[(static_cast<size_t>(y) * f.width + x) * 3 + c];
      const int n = (y1 - y0) * (x1 - x0);
      for (int c = 0; c < 3; ++c)
        out[(static_cast<size_t>(v) * size + u) * 3 + c] =
            static_cast<uint8_t>((sum[c] + n / 2) / n);
    }
  }
  return out;
}

std::vector<uint8_t> resize_depth_decimetres(const Frame& f, int size) {
  SKY_DEMAND(f.depth.size() == f.pixels() && f.width >= size && f.height >= size);
  constexpr float kFar = 25.5f;
  std::vector<uint8_t> out(static_cast<size_t>(size) * size);
  for (int v = 0; v < size; ++v) {
    const int y0 = v * f.height / size, y1 = (v + 1) * f.height / size;
    for (int u = 0; u < size; ++u) {
      const int x0 = u * f.width / size, x1 = (u + 1) * f.width / size;
      double sum = 0;
      for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) {
          const float d = f.depth[static_cast<size_t>(y) * f.width + x];
          sum += d > 0.f ? std::min(d, kFar) : kFar;
        }
      const double mean = sum / ((y1 - y0) * (x1 - x0));
      out[static_cast<size_t>(v) * size + u] = static_cast<uint8_t>(std::lround(mean * 10.0));
    }
  }
  return out;
}

double psnr(const Frame& a, const Frame& b) {
  SKY_DEMAND(a.width == b.width && a.height == b.height && a.rgb.size() == b.rgb.size());
  SKY_DEMAND(!a.rgb.empty());
  double sum = 0.0;
  for (size_t i = 0; i < a.rgb.size(); ++i) {
    const double d = static_cast<double>(a.rgb[i]) - static_cast<double>(b.rgb[i]);
    sum += d * d;
  }
  if (sum == 0.0) return std::numeric_limits<double>::infinity();
  const double mse = sum / static_cast<double>(a.rgb.size());
  return 10.0 * std::log10(255.0 * 255.0 / mse);
}

}  // namespace skytopia::render
