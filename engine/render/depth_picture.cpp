#include "engine/render/depth_picture.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "engine/core/error.h"

namespace skytopia::render {
namespace {

// Near to far.
constexpr std::array<std::array<float, 3>, 5> kStops = {
    {{255, 250, 190}, {255, 175, 20}, {215, 55, 35}, {105, 25, 120}, {20, 12, 60}}};

std::array<uint8_t, 3> colour(float t) {
  const float x = std::clamp(t, 0.f, 1.f) * (kStops.size() - 1);
  const size_t i = std::min(static_cast<size_t>(x), kStops.size() - 2);
  const float f = x - static_cast<float>(i);
  std::array<uint8_t, 3> c{};
  for (int k = 0; k < 3; ++k)
    c[k] = static_cast<uint8_t>(std::lround(kStops[i][k] * (1 - f) + kStops[i + 1][k] * f));
  return c;
}

}  // namespace

Frame depth_picture(const Frame& depth, float far) {
  SKY_DEMAND(depth.depth.size() == depth.pixels() && far > 0);
  Frame out = Frame::sized(depth.width, depth.height, false, false);
  const float scale = 1.f / std::log1p(far);
  for (size_t p = 0; p < depth.pixels(); ++p) {
    const float d = depth.depth[p];
    const std::array<uint8_t, 3> c =
        d > 0 ? colour(std::log1p(d) * scale) : std::array<uint8_t, 3>{0, 0, 0};
    std::copy(c.begin(), c.end(), out.rgb.begin() + static_cast<std::ptrdiff_t>(p * 3));
  }
  return out;
}

Frame side_by_side(const std::vector<const Frame*>& frames) {
  SKY_DEMAND(!frames.empty());
  const int height = frames.front()->height;
  std::vector<int> widths;
  int width = 0;
  for (const Frame* f : frames) {
    widths.push_back(static_cast<int>(std::lround(f->width * double(height) / f->height)));
    width += widths.back();
  }
  Frame out = Frame::sized(width, height, false, false);
  int left = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    const Frame& f = *frames[i];
    for (int v = 0; v < height; ++v)
      for (int u = 0; u < widths[i]; ++u) {
        const int su = std::min(f.width - 1, u * f.width / widths[i]);
        const int sv = std::min(f.height - 1, v * f.height / height);
        const uint8_t* from = &f.rgb[(static_cast<size_t>(sv) * f.width + su) * 3];
        std::copy(from, from + 3, &out.rgb[(static_cast<size_t>(v) * width + left + u) * 3]);
      }
    left += widths[i];
  }
  return out;
}

}  // namespace skytopia::render
