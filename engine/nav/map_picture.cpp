#include "engine/nav/map_picture.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "engine/core/error.h"

namespace skytopia::nav {
namespace {

using Rgb = std::array<uint8_t, 3>;
constexpr Rgb kUnseen = {128, 128, 128}, kSeenFree = {235, 235, 228}, kOccupied = {30, 30, 36};
constexpr Rgb kTrack = {40, 110, 230}, kPlan = {245, 140, 20}, kGoal = {30, 170, 60};

// The cells shown: a box around what was seen, the track and the goal.
struct Window {
  int i0, j0, i1, j1;  // inclusive
};

Window window_of(const FlightMap& map, const std::vector<Eigen::Vector2f>& track) {
  Window w{map.nx(), map.ny(), -1, -1};
  const auto take = [&](int i, int j) {
    w = {std::min(w.i0, i), std::min(w.j0, j), std::max(w.i1, i), std::max(w.j1, j)};
  };
  for (int j = 0; j < map.ny(); ++j)
    for (int i = 0; i < map.nx(); ++i)
      if (map.score(i, j) != 0) take(i, j);
  for (const Eigen::Vector2f& p : track) take(map.cell_of(p).x(), map.cell_of(p).y());
  take(map.cell_of(Eigen::Vector2f::Zero()).x(), map.cell_of(Eigen::Vector2f::Zero()).y());
  const int margin = static_cast<int>(std::ceil(1.f / map.cell()));
  return {std::max(0, w.i0 - margin), std::max(0, w.j0 - margin),
          std::min(map.nx() - 1, w.i1 + margin), std::min(map.ny() - 1, w.j1 + margin)};
}

class Canvas {
 public:
  Canvas(const Window& w, int scale)
      : w_(w),
        scale_(scale),
        frame_(render::Frame::sized((w.i1 - w.i0 + 1) * scale, (w.j1 - w.j0 + 1) * scale, false,
                                    false)) {}
  // Fills cell (i, j), north (larger j) up.
  void cell(int i, int j, const Rgb& c) {
    if (i < w_.i0 || i > w_.i1 || j < w_.j0 || j > w_.j1) return;
    const int x0 = (i - w_.i0) * scale_, y0 = (w_.j1 - j) * scale_;
    for (int y = y0; y < y0 + scale_; ++y)
      for (int x = x0; x < x0 + scale_; ++x)
        std::copy(c.begin(), c.end(),
                  frame_.rgb.begin() + (static_cast<size_t>(y) * frame_.width + x) * 3);
  }
  // Marks the cells along a polyline.
  void line(const FlightMap& map, const std::vector<Eigen::Vector2f>& points, const Rgb& c) {
    for (size_t k = 1; k < points.size(); ++k) {
      const float length = (points[k] - points[k - 1]).norm();
      const int steps = std::max(1, static_cast<int>(std::ceil(2 * length / map.cell())));
      for (int s = 0; s <= steps; ++s) {
        const Eigen::Vector2i q = map.cell_of(points[k - 1] + (points[k] - points[k - 1]) *
                                                                  (static_cast<float>(s) / steps));
        cell(q.x(), q.y(), c);
      }
    }
  }
  render::Frame take() { return std::move(frame_); }

 private:
  Window w_;
  int scale_;
  render::Frame frame_;
};

}  // namespace

render::Frame map_picture(const FlightMap& map, const std::vector<Eigen::Vector2f>& track,
                          const std::optional<Path>& plan, int pixels_per_cell) {
  SKY_DEMAND(pixels_per_cell >= 1);
  const Window w = window_of(map, track);
  Canvas canvas(w, pixels_per_cell);
  for (int j = w.j0; j <= w.j1; ++j)
    for (int i = w.i0; i <= w.i1; ++i)
      canvas.cell(i, j,
                  map.score(i, j) > 0   ? kOccupied
                  : map.score(i, j) < 0 ? kSeenFree
                                        : kUnseen);
  if (plan) canvas.line(map, plan->points, kPlan);
  canvas.line(map, track, kTrack);
  const Eigen::Vector2i goal = map.cell_of(Eigen::Vector2f::Zero());
  for (int dj = -1; dj <= 1; ++dj)
    for (int di = -1; di <= 1; ++di) canvas.cell(goal.x() + di, goal.y() + dj, kGoal);
  return canvas.take();
}

}  // namespace skytopia::nav
