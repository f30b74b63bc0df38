// One rendered image: 8-bit colour, and on request the expected depth and the accumulated opacity.
//
//   render::Frame f = renderer.render(camera, {.depth = true});
//   uint8_t red = f.rgb[(v * f.width + u) * 3 + 0];
//   float metres = f.depth[v * f.width + u];
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace skytopia::render {

struct Frame {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;  ///< [height][width][3], row 0 at the top
  /// [height][width] expected z-depth in metres along the camera axis, normalised by `alpha`
  /// (sum of depth·weight / sum of weight); 0 where nothing was drawn. Empty unless asked for.
  std::vector<float> depth;
  /// [height][width] 1 − final transmittance, in [0, 1]. Empty unless asked for.
  std::vector<float> alpha;

  size_t pixels() const { return static_cast<size_t>(width) * static_cast<size_t>(height); }

  /// A black frame of this size, with depth and alpha planes when asked for.
  static Frame sized(int width, int height, bool with_depth, bool with_alpha) {
    Frame f;
    f.width = width;
    f.height = height;
    f.rgb.resize(f.pixels() * 3);
    if (with_depth) f.depth.resize(f.pixels());
    if (with_alpha) f.alpha.resize(f.pixels());
    return f;
  }
};

/// A colour channel as a byte: clamped to [0, 1], then rounded to nearest (half up).
inline uint8_t to_byte(float v) {
  return static_cast<uint8_t>((v < 0.f ? 0.f : v > 1.f ? 1.f : v) * 255.f + 0.5f);
}

/// The RGB of `f` area-averaged to size×size ([size][size][3]): each output pixel averages the
/// source block [floor(i·W/size), floor((i+1)·W/size)) in both axes, rounded to nearest. How a
/// policy shrinks the 256² render to its input, and how collection stores frames.
std::vector<uint8_t> resize_area(const Frame& f, int size);

/// The depth plane of `f` area-averaged to size×size ([size][size]) in decimetres, rounded and
/// capped at 255 (25.5 m); where nothing was drawn (depth 0: the sky) counts as 255. The auxiliary
/// depth target that collection stores.
std::vector<uint8_t> resize_depth_decimetres(const Frame& f, int size);

/// Peak signal-to-noise ratio between two RGB8 frames of the same size, dB (infinity when equal).
double psnr(const Frame& a, const Frame& b);

}  // namespace skytopia::render
