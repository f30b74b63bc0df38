#include "engine/render/tile_rasterizer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "engine/core/error.h"
#include "engine/render/simd.h"

namespace skytopia::render {

namespace {

constexpr int kChunkBits = 13;
constexpr int kChunk = 1 << kChunkBits;  // Gaussians per projection task
static_assert(sizeof(TileRasterizer::Splat) == 64, "one cache line a splat");

// [begin, end) of part t when n items are cut into `parts` nearly equal runs.
std::pair<size_t, size_t> part_of(size_t n, int t, int parts) {
  return {n * static_cast<size_t>(t) / static_cast<size_t>(parts),
          n * static_cast<size_t>(t + 1) / static_cast<size_t>(parts)};
}

uint32_t float_bits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u;
}

// What compositing a tile reads and writes.
struct TileJob {
  const uint32_t* start;    // [tiles + 1] offsets into entries
  const uint32_t* entries;  // indices into splats, per tile in depth order
  const TileRasterizer::Splat* splats;
  Intrinsics k;
  int tiles_x;
  RenderOptions options;
  float depth_scale;
  Frame* frame;
};

// Composites one tile with vectors of L::kCount lanes: kTileSize / L::kCount vectors ("parts") per
// tile row.
template <typename L, bool kDepth>
[[gnu::always_inline]] inline void composite(const TileJob& job, int tile) {
  using F = typename L::F;
  using I = typename L::I;
  constexpr int kLanes = L::kCount;
  constexpr int kParts = kTileSize / kLanes;
  const Intrinsics& k = job.k;
  const int tiles_x = job.tiles_x;
  constexpr int kVectors = kTileSize * kParts;
  const int tx0 = (tile % tiles_x) * kTileSize;
  const int ty0 = (tile / tiles_x) * kTileSize;
  const int cols = std::min(kTileSize, k.width - tx0);
  const int rows = std::min(kTileSize, k.height - ty0);

  // Per part of a row: transmittance, colour, depth, and the pixels still compositing. A pixel
  // stops (INRIA's `done`) when the next splat would take T below 1e-4; it keeps its T.
  std::array<F, kParts> lane_x;
  std::array<I, kParts> in_image;
  for (int h = 0; h < kParts; ++h) {
    lane_x[h] = simd::iota<F>(static_cast<float>(tx0 + h * kLanes));
    in_image[h] = simd::iota<F>(static_cast<float>(h * kLanes)) < static_cast<float>(cols);
  }
  std::array<F, kVectors> trans, red, green, blue, depth;
  std::array<I, kVectors> live;
  std::array<bool, kVectors> vector_live;
  int live_vectors = 0;
  for (int v = 0; v < kVectors; ++v) {
    trans[v] = simd::splat<F>(1.f);
    red[v] = green[v] = blue[v] = depth[v] = F{};
    live[v] = v / kParts < rows ? in_image[v % kParts] : I{};
    vector_live[v] = simd::any(live[v]);
    live_vectors += vector_live[v];
  }

  constexpr uint32_t kPrefetch = 8;
  const uint32_t end = job.start[static_cast<size_t>(tile) + 1];
  for (uint32_t e = job.start[static_cast<size_t>(tile)]; e < end && live_vectors > 0; ++e) {
    // The lists skip through the depth-sorted splats, which no hardware prefetcher follows.
    if (e + kPrefetch < end) __builtin_prefetch(&job.splats[job.entries[e + kPrefetch]]);
    const TileRasterizer::Splat& s = job.splats[job.entries[e]];
    // Only the parts of rows that meet the box where α can reach 1/255 are visited; within one,
    // every lane is evaluated and the α test drops those outside, as in the per-pixel loop.
    const int x0 = std::max(tx0, static_cast<int>(s.box[0]));
    const int y0 = std::max(ty0, static_cast<int>(s.box[1]));
    const int x1 = std::min(tx0 + cols - 1, static_cast<int>(s.box[2]));
    const int y1 = std::min(ty0 + rows - 1, static_cast<int>(s.box[3]));
    if (y0 > y1 || x0 > x1) continue;
    const int p0 = (x0 - tx0) / kLanes, p1 = (x1 - tx0) / kLanes;
    for (int h = p0; h <= p1; ++h) {
      const F dx = s.x - lane_x[h];
      const F along_x = -0.5f * (s.conic[0] * dx * dx);
      const F cross = s.conic[1] * dx;
      for (int y = y0; y <= y1; ++y) {
        const int v = (y - ty0) * kParts + h;
        if (!vector_live[v]) continue;
        const float dy = s.y - static_cast<float>(y);
        const F power = (along_x - 0.5f * (s.conic[2] * dy * dy)) - cross * dy;
        const F alpha = simd::min(simd::splat<F>(kMaxAlpha),
                                  s.opacity * simd::exp_nonpositive<L>(simd::min(power, F{})));
        const I ok = live[v] & (power <= 0.f) & (alpha >= kMinAlpha);
        const F next = trans[v] * (1.f - alpha);
        const I stop = ok & (next < kMinTransmittance);
        const I add = ok & ~stop;
        const F w = add ? alpha * trans[v] : F{};
        red[v] += s.color[0] * w;
        green[v] += s.color[1] * w;
        blue[v] += s.color[2] * w;
        if constexpr (kDepth) depth[v] += s.depth * w;
        trans[v] = add ? next : trans[v];
        if (simd::any(stop)) {
          live[v] &= ~stop;
          if (!simd::any(live[v])) {
            vector_live[v] = false;
            --live_vectors;
          }
        }
      }
    }
  }

  for (int r = 0; r < rows; ++r) {
    const size_t row = static_cast<size_t>(ty0 + r) * static_cast<size_t>(k.width);
    for (int c = 0; c < cols; ++c) {
      const size_t out = row + static_cast<size_t>(tx0 + c);
      const int v = r * kParts + c / kLanes, lane = c % kLanes;
      const float t = trans[v][lane];
      job.frame->rgb[out * 3 + 0] = to_byte(red[v][lane] + t * job.options.background[0]);
      job.frame->rgb[out * 3 + 1] = to_byte(green[v][lane] + t * job.options.background[1]);
      job.frame->rgb[out * 3 + 2] = to_byte(blue[v][lane] + t * job.options.background[2]);
      const float a = 1.f - t;
      if (job.options.alpha) job.frame->alpha[out] = a;
      if constexpr (kDepth)
        job.frame->depth[out] = a > 1e-6f ? depth[v][lane] / a * job.depth_scale : 0.f;
    }
  }
}

void composite_portable(const TileJob& job, int tile) {
  if (job.options.depth) {
    composite<simd::Lanes<4>, true>(job, tile);
  } else {
    composite<simd::Lanes<4>, false>(job, tile);
  }
}

#if defined(__x86_64__)
[[gnu::target("avx2,fma")]] void composite_avx2(const TileJob& job, int tile) {
  if (job.options.depth) {
    composite<simd::Lanes<8>, true>(job, tile);
  } else {
    composite<simd::Lanes<8>, false>(job, tile);
  }
}

bool has_avx2() { return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"); }
#else

void composite_avx2(const TileJob& job, int tile) { composite_portable(job, tile); }
bool has_avx2() { return false; }
#endif

}  // namespace

TileRasterizer::TileRasterizer(int threads, Isa isa)
    : pool_(threads), avx2_(isa == Isa::kBest && has_avx2()) {}

void TileRasterizer::set_cloud(const scene::GaussianCloud& cloud,
                               const scene::Transform& world_from_cloud) {
  SKY_DEMAND(cloud.consistent());
  n_ = cloud.size();
  sh_degree_ = cloud.sh_degree;
  sh_stride_ = cloud.sh_stride();
  world_from_cloud_ = world_from_cloud;
  px_.resize(n_);
  py_.resize(n_);
  pz_.resize(n_);
  cov_.resize(n_ * 6);
  max_sigma_.resize(n_);
  opacity_ = cloud.opacities;
  sh_ = cloud.sh;
  for (size_t i = 0; i < n_; ++i) {
    px_[i] = cloud.positions[i].x();
    py_[i] = cloud.positions[i].y();
    pz_[i] = cloud.positions[i].z();
    covariance_3d(cloud.scales[i], cloud.rotations[i], &cov_[i * 6]);
    max_sigma_[i] = cloud.scales[i].cwiseAbs().maxCoeff();
  }
}

void TileRasterizer::project_chunk(const FrameView& f, int c) {
  std::vector<uint32_t>& out = candidates_[static_cast<size_t>(c)];
  std::vector<Splat>& splats = chunk_splats_[static_cast<size_t>(c)];
  const size_t begin = static_cast<size_t>(c) * kChunk;
  const size_t end = std::min(n_, begin + kChunk);
  // First a branch-free pass that keeps the Gaussians that may show, then the full projection.
  // α = min(0.99, o·e^power) ≤ o, so a Gaussian fainter than 1/255 never shows.
  out.resize(end - begin);
  size_t kept = 0;
  for (size_t i = begin; i < end; ++i) {
    const float p[3] = {px_[i], py_[i], pz_[i]};
    out[kept] = static_cast<uint32_t>(i);
    kept += static_cast<size_t>(!(f.bound.misses(p, max_sigma_[i]) | (opacity_[i] < kMinAlpha)));
  }
  // Sized up front and counted in a local: the vectors' headers sit side by side for all the
  // chunks, and growing them one by one would bounce their cache line between the threads.
  splats.resize(kept);
  size_t visible = 0;
  for (size_t j = 0; j < kept; ++j) {
    const size_t i = out[j];
    const float p[3] = {px_[i], py_[i], pz_[i]};
    Splat2d s;
    if (!project(f.view.view, f.k, p, &cov_[i * 6], &s)) continue;
    const TileRect rect = tile_rect(s.x, s.y, s.radius, f.tiles_x, f.tiles_y);
    if (rect.empty()) continue;

    Splat& out_splat = splats[visible++];
    out_splat.x = s.x;
    out_splat.y = s.y;
    std::copy(s.conic, s.conic + 3, out_splat.conic);
    out_splat.opacity = opacity_[i];
    out_splat.depth = s.depth;
    // α ≥ 1/255 needs dᵀ·conic·d ≤ 2·ln(255·o): an ellipse whose box has half-sizes
    // sqrt(q·cov_xx) and sqrt(q·cov_yy) (widened a little against rounding). A conic that is
    // not positive definite gets the whole image.
    const float q = 2.f * std::log(opacity_[i] / kMinAlpha);
    const bool definite = s.cov[0] * s.cov[2] - s.cov[1] * s.cov[1] > 0.f;
    const float reach_x = definite ? std::sqrt(q * s.cov[0]) + 0.01f : 1e9f;
    const float reach_y = definite ? std::sqrt(q * s.cov[2]) + 0.01f : 1e9f;
    auto pixel = [](float v, int size) {
      return static_cast<int16_t>(std::clamp(v, -1.f, static_cast<float>(size)));
    };
    out_splat.box[0] = pixel(std::floor(s.x - reach_x), f.k.width);
    out_splat.box[1] = pixel(std::floor(s.y - reach_y), f.k.height);
    out_splat.box[2] = pixel(std::ceil(s.x + reach_x), f.k.width);
    out_splat.box[3] = pixel(std::ceil(s.y + reach_y), f.k.height);
    out_splat.tiles[0] = static_cast<int16_t>(rect.x0);
    out_splat.tiles[1] = static_cast<int16_t>(rect.y0);
    out_splat.tiles[2] = static_cast<int16_t>(rect.x1);
    out_splat.tiles[3] = static_cast<int16_t>(rect.y1);
    const Eigen::Vector3f dir =
        (Eigen::Vector3f(p[0], p[1], p[2]) - f.view.camera_position).normalized();
    const Eigen::Vector3f rgb =
        sh_color(sh_degree_, &sh_[i * static_cast<size_t>(sh_stride_)], dir);
    out_splat.color[0] = rgb.x();
    out_splat.color[1] = rgb.y();
    out_splat.color[2] = rgb.z();
  }
  splats.resize(visible);
}

[[gnu::target("avx2,fma")]] void TileRasterizer::project_chunk_avx2(const FrameView& f, int c) {
  project_chunk(f, c);
}

void TileRasterizer::project_all(const CloudView& view, const Intrinsics& k, int tiles_x,
                                 int tiles_y) {
  const int chunks = static_cast<int>((n_ + kChunk - 1) / kChunk);
  chunk_splats_.resize(static_cast<size_t>(chunks));
  candidates_.resize(static_cast<size_t>(chunks));
  const FrameView f{view, ImageBound(view.view, k, tiles_x, tiles_y), k, tiles_x, tiles_y};
  pool_.run(chunks, [&](int c) {
    if (avx2_) {
      project_chunk_avx2(f, c);
    } else {
      project_chunk(f, c);
    }
  });
}

void TileRasterizer::sort_by_depth() {
  // A splat is named by (chunk << kChunkBits) | its place in the chunk, so the sort's input is in
  // Gaussian index order, and the stable sort leaves equal depths in that order.
  const int chunks = static_cast<int>(chunk_splats_.size());
  std::vector<size_t> offset(static_cast<size_t>(chunks) + 1, 0);
  for (int c = 0; c < chunks; ++c) offset[c + 1] = offset[c] + chunk_splats_[c].size();
  const size_t m = offset.back();
  keys_.resize(m);
  order_.resize(m);
  pool_.run(chunks, [&](int c) {
    const std::vector<Splat>& splats = chunk_splats_[static_cast<size_t>(c)];
    for (size_t j = 0; j < splats.size(); ++j) {
      // Depths are > 0.2, so their IEEE bits order like the values.
      keys_[offset[c] + j] = float_bits(splats[j].depth);
      order_[offset[c] + j] = static_cast<uint32_t>(c) << kChunkBits | static_cast<uint32_t>(j);
    }
  });
  order_tmp_.resize(m);
  keys_tmp_.resize(m);
  // Least-significant-digit radix sort, 8 bits a pass, on all threads: each counts the digits of
  // its slice, and slice t writes each digit's keys after those of slices before it, so the sort
  // stays stable and equal depths keep index order. A pass with one digit value is skipped.
  const int slices = pool_.size();
  radix_count_.resize(static_cast<size_t>(slices));
  for (int shift = 0; shift < 32; shift += 8) {
    auto digit = [shift](uint32_t key) { return (key >> shift) & 0xFF; };
    pool_.run(slices, [&](int t) {
      std::array<uint32_t, 256>& count = radix_count_[static_cast<size_t>(t)];
      count.fill(0);
      const auto [begin, end] = part_of(m, t, slices);
      for (size_t j = begin; j < end; ++j) ++count[digit(keys_[j])];
    });
    uint32_t total = 0;
    bool one_digit = false;
    for (int b = 0; b < 256; ++b) {
      uint32_t in_digit = 0;
      for (int t = 0; t < slices; ++t) {
        const uint32_t c = radix_count_[static_cast<size_t>(t)][b];
        radix_count_[static_cast<size_t>(t)][b] = total;  // becomes slice t's write cursor
        total += c;
        in_digit += c;
      }
      one_digit |= in_digit == m;
    }
    if (one_digit) continue;
    pool_.run(slices, [&](int t) {
      std::array<uint32_t, 256>& cursor = radix_count_[static_cast<size_t>(t)];
      const auto [begin, end] = part_of(m, t, slices);
      for (size_t j = begin; j < end; ++j) {
        const uint32_t slot = cursor[digit(keys_[j])]++;
        keys_tmp_[slot] = keys_[j];
        order_tmp_[slot] = order_[j];
      }
    });
    keys_.swap(keys_tmp_);
    order_.swap(order_tmp_);
  }
  sorted_.resize(m);
  pool_.run(slices, [&](int t) {
    const auto [begin, end] = part_of(m, t, slices);
    for (size_t j = begin; j < end; ++j) {
      const uint32_t o = order_[j];
      sorted_[j] = chunk_splats_[o >> kChunkBits][o & (kChunk - 1)];
    }
  });
}

void TileRasterizer::bin(int tiles_x, int tiles_y) {
  // Each thread bins one slice of the depth-sorted splats; slice t's entries go after slice t-1's
  // in every tile, so the tile lists stay in depth order.
  const size_t tiles = static_cast<size_t>(tiles_x) * static_cast<size_t>(tiles_y);
  const int slices = pool_.size();
  const size_t m = sorted_.size();
  tile_count_.resize(static_cast<size_t>(slices));
  pool_.run(slices, [&](int t) {
    std::vector<uint32_t>& count = tile_count_[static_cast<size_t>(t)];
    count.assign(tiles, 0);
    const auto [begin, end] = part_of(m, t, slices);
    for (size_t j = begin; j < end; ++j) {
      const int16_t* r = sorted_[j].tiles;
      for (int ty = r[1]; ty < r[3]; ++ty) {
        for (int tx = r[0]; tx < r[2]; ++tx) ++count[static_cast<size_t>(ty * tiles_x + tx)];
      }
    }
  });
  tile_start_.assign(tiles + 1, 0);
  for (size_t tile = 0; tile < tiles; ++tile) {
    uint32_t total = tile_start_[tile];
    for (int t = 0; t < slices; ++t) {
      const uint32_t c = tile_count_[static_cast<size_t>(t)][tile];
      tile_count_[static_cast<size_t>(t)][tile] = total;  // becomes slice t's write cursor
      total += c;
    }
    tile_start_[tile + 1] = total;
  }
  tile_entries_.resize(tile_start_[tiles]);
  pool_.run(slices, [&](int t) {
    std::vector<uint32_t>& cursor = tile_count_[static_cast<size_t>(t)];
    const auto [begin, end] = part_of(m, t, slices);
    for (size_t j = begin; j < end; ++j) {
      const int16_t* r = sorted_[j].tiles;
      for (int ty = r[1]; ty < r[3]; ++ty) {
        for (int tx = r[0]; tx < r[2]; ++tx) {
          tile_entries_[cursor[static_cast<size_t>(ty * tiles_x + tx)]++] =
              static_cast<uint32_t>(j);
        }
      }
    }
  });
}

Frame TileRasterizer::render(const Camera& camera, const RenderOptions& options) {
  const Intrinsics& k = camera.intrinsics();
  Frame frame = Frame::sized(k.width, k.height, options.depth, options.alpha);
  const int tiles_x = (k.width + kTileSize - 1) / kTileSize;
  const int tiles_y = (k.height + kTileSize - 1) / kTileSize;
  SKY_DEMAND(tiles_x <= INT16_MAX && tiles_y <= INT16_MAX);
  const CloudView view = cloud_view(camera, world_from_cloud_);
  project_all(view, k, tiles_x, tiles_y);
  sort_by_depth();
  bin(tiles_x, tiles_y);
  const TileJob job{tile_start_.data(),
                    tile_entries_.data(),
                    sorted_.data(),
                    k,
                    tiles_x,
                    options,
                    view.depth_scale,
                    &frame};
  const bool wide = avx2_;
  pool_.run(tiles_x * tiles_y, [&](int tile) {
    if (wide) {
      composite_avx2(job, tile);
    } else {
      composite_portable(job, tile);
    }
  });
  return frame;
}

}  // namespace skytopia::render
