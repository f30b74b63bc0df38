// PNG files for frames, through OpenCV's imgcodecs.
//
//   render::write_png(frame, "view.png");          // 8-bit RGB
//   render::write_depth_png(frame, "depth.png");   // 16-bit millimetres, 0 = nothing drawn
//   render::Frame goal = render::read_png("goal.png");
//
// Writes go through a temporary file and a rename, so an existing image is never left half
// written. Failures throw core::InputError naming the path.
#pragma once

#include <string>

#include "engine/render/frame.h"

namespace skytopia::render {

void write_png(const Frame& frame, const std::string& path);
/// frame.depth as 16-bit grey in millimetres (clamped to 65.535 m).
void write_depth_png(const Frame& frame, const std::string& path);
/// An 8-bit image of any channel count, as RGB.
Frame read_png(const std::string& path);

}  // namespace skytopia::render
