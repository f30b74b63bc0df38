// A slow per-pixel renderer that is obviously correct, for tests only: the fast backends are held
// to it. It re-derives the INRIA forward pass in double precision and in the world frame, from the
// formulas rather than from splat.h, so a slip in either shows up as a difference.
//
//   render::Frame want = render::render_reference(cloud, transform, camera);
//   EXPECT_GE(render::psnr(cpu.render(camera), want), 45.0);
//
// Every pixel walks every Gaussian in depth order (ties by index) and keeps those whose tile
// rectangle holds the pixel's tile, exactly as a tile rasterizer's lists would.
#pragma once

#include "engine/render/renderer.h"

namespace skytopia::render {

Frame render_reference(const scene::GaussianCloud& cloud, const scene::Transform& world_from_cloud,
                       const Camera& camera, const RenderOptions& options = {});

}  // namespace skytopia::render
