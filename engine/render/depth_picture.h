// Depth planes as pictures a person can read, and views side by side: what `scene render
// --depth-net` writes to show a depth network's prediction beside the renderer's depth.
//
//   render::Frame near_bright = render::depth_picture(frame);            // colour from depth
//   render::Frame row = render::side_by_side({&view, &near_bright});    // one image, left to right
//
// Colours follow log(1 + d) from bright yellow (at the camera) through orange and red to dark
// blue at `far` metres and beyond; black where nothing was drawn (depth 0, the sky).
#pragma once

#include <vector>

#include "engine/render/frame.h"

namespace skytopia::render {

/// An RGB frame of `depth`'s size; `depth` must carry its depth plane.
Frame depth_picture(const Frame& depth, float far = 25.5f);

/// The frames' colour planes left to right, each scaled (nearest pixel) to the first's height.
Frame side_by_side(const std::vector<const Frame*>& frames);

}  // namespace skytopia::render
