// The CPU backend: a multithreaded tile rasterizer that follows the INRIA forward pass (splat.h).
//
//   render::TileRasterizer cpu(2);            // two threads
//   cpu.set_cloud(scene.gaussians, scene.spec.transform);
//   render::Frame f = cpu.render(camera, {.depth = true});
//
// Per frame: every Gaussian is projected in parallel (culled at the near plane or off-image), the
// survivors are radix-sorted by camera depth (ties by index, as the CUDA radix sort leaves them),
// binned into 16×16-pixel tiles in that order so that each tile's list is already depth-sorted,
// and the tiles are composited front to back on all threads, a tile row of 16 pixels per vector
// (simd.h). Within a tile a splat only visits the rows where its α can reach 1/255, which gives the
// same image as visiting them all.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "engine/core/thread_pool.h"
#include "engine/render/renderer.h"

namespace skytopia::render {

class TileRasterizer final : public Renderer {
 public:
  /// Which vector code composites the tiles: kBest picks 8-lane AVX2 where the CPU has it, and
  /// kPortable always uses the 4-lane code every target has (tests hold both to the reference).
  enum class Isa { kBest, kPortable };

  /// `threads` counts the calling thread; 0 means one per hardware thread.
  explicit TileRasterizer(int threads = 0, Isa isa = Isa::kBest);

  std::string name() const override { return "cpu"; }
  void set_cloud(const scene::GaussianCloud& cloud,
                 const scene::Transform& world_from_cloud = {}) override;
  Frame render(const Camera& camera, const RenderOptions& options = {}) override;

  int threads() const { return pool_.size(); }
  /// "avx2" or "portable".
  std::string isa() const { return avx2_ ? "avx2" : "portable"; }

  /// A projected, coloured Gaussian ready for compositing: one cache line.
  struct alignas(64) Splat {
    float x, y;      ///< centre, pixels
    float conic[3];  ///< inverse 2D covariance
    float opacity;
    float color[3];
    float depth;       ///< camera z, cloud units
    int16_t tiles[4];  ///< TileRect x0, y0, x1, y1
    /// Pixels x0, y0, x1, y1 (inclusive, clamped to the image) of the box where α can reach 1/255.
    int16_t box[4];
  };

 private:
  // What every projection task of a frame shares.
  struct FrameView {
    CloudView view;
    ImageBound bound;
    Intrinsics k;
    int tiles_x, tiles_y;
  };
  void project_all(const CloudView& view, const Intrinsics& k, int tiles_x, int tiles_y);
  /// Culls, projects and colours chunk c; the AVX2 build of the same code is used where it runs.
  [[gnu::always_inline]] inline void project_chunk(const FrameView& f, int c);
  void project_chunk_avx2(const FrameView& f, int c);
  void sort_by_depth();
  void bin(int tiles_x, int tiles_y);
  core::ThreadPool pool_;
  bool avx2_ = false;

  // The cloud, structure of arrays.
  size_t n_ = 0;
  int sh_degree_ = 0;
  int sh_stride_ = 3;
  std::vector<float> px_, py_, pz_;
  std::vector<float> cov_;        ///< [n][6], covariance_3d's layout
  std::vector<float> max_sigma_;  ///< [n] largest scale, for ImageBound
  std::vector<float> opacity_;
  std::vector<float> sh_;
  scene::Transform world_from_cloud_;

  // Per-frame scratch, kept between frames.
  std::vector<std::vector<uint32_t>> candidates_;  ///< per chunk, Gaussians that may show
  std::vector<std::vector<Splat>> chunk_splats_;   ///< per chunk, the splats that survived
  std::vector<uint32_t> order_, order_tmp_;  ///< splats (chunk << 13 | place), sorted by depth
  std::vector<uint32_t> keys_, keys_tmp_;
  std::vector<std::array<uint32_t, 256>> radix_count_;  ///< per thread slice, per digit
  std::vector<Splat> sorted_;                           ///< splats in depth order
  std::vector<uint32_t> tile_start_;                    ///< [tiles + 1] offsets into tile_entries_
  std::vector<std::vector<uint32_t>> tile_count_;       ///< per thread slice, per tile
  std::vector<uint32_t> tile_entries_;  ///< indices into sorted_, per tile in depth order
};

}  // namespace skytopia::render
