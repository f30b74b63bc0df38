#include "engine/render/frame.h"

#include <cmath>
#include <limits>

#include "engine/core/error.h"

namespace skytopia::render {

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
