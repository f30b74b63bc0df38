// PNG files for frames, through OpenCV's imgcodecs.
//
//   render::write_png(frame, "view.png");          // 8-bit RGB
//   render::write_depth_png(frame, "depth.png");   // 16-bit millimetres, 0 = nothing drawn
//   render::Frame goal = render::read_png("goal.png");
//   render::write_jpeg(frame, "000042.jpg", 90);            // what recordings and streams use
//   std::vector<uint8_t> jpg = render::encode_jpeg(frame, 80);
//
// Writes go through a temporary file and a rename, so an existing image is never left half
// written. Failures throw core::InputError naming the path.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "engine/render/frame.h"

namespace skytopia::render {

void write_png(const Frame& frame, const std::string& path);
/// frame.depth as 16-bit grey in millimetres (clamped to 65.535 m).
void write_depth_png(const Frame& frame, const std::string& path);
/// Baseline JPEG, `quality` 1..100.
void write_jpeg(const Frame& frame, const std::string& path, int quality = 90);
std::vector<uint8_t> encode_jpeg(const Frame& frame, int quality = 90);
/// A PNG or JPEG in memory, as RGB; throws core::InputError naming `source` if it is not one.
Frame decode_image(std::span<const uint8_t> bytes, const std::string& source);
/// An 8-bit image of any channel count, as RGB.
Frame read_png(const std::string& path);

}  // namespace skytopia::render
