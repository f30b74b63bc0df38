#include "engine/nav/planner.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <queue>
#include <utility>

namespace skytopia::nav {
namespace {

constexpr double kSqrt2 = 1.4142135623730951;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Move {
  int di, dj;
  double cost;  // in cells
};
// A fixed order, so that equal-cost alternatives are always resolved the same way.
constexpr Move kMoves[8] = {{1, 0, 1.0},    {-1, 0, 1.0},    {0, 1, 1.0},     {0, -1, 1.0},
                            {1, 1, kSqrt2}, {1, -1, kSqrt2}, {-1, 1, kSqrt2}, {-1, -1, kSqrt2}};

// A diagonal move may not cut a blocked corner: both cells beside it must be free too.
bool can_move(const OccupancyGrid& grid, int i, int j, const Move& m) {
  if (!grid.free(i + m.di, j + m.dj)) return false;
  if (m.di != 0 && m.dj != 0) return grid.free(i + m.di, j) && grid.free(i, j + m.dj);
  return true;
}

std::vector<Eigen::Vector2i> trace_back(const OccupancyGrid& grid,
                                        const std::vector<int32_t>& parent, int32_t goal) {
  std::vector<Eigen::Vector2i> cells;
  for (int32_t c = goal; c >= 0; c = parent[static_cast<size_t>(c)]) {
    cells.emplace_back(c % grid.nx(), c / grid.nx());
  }
  std::reverse(cells.begin(), cells.end());
  return cells;
}

// Plain Dijkstra from `start`, stopping once `goal` (a cell index, or -1 for none) is settled.
// Distances are in cells; `parent` is -1 at the start and at unreached cells.
void dijkstra_search(const OccupancyGrid& grid, const Eigen::Vector2i& start, int32_t goal,
                     std::vector<double>* dist, std::vector<int32_t>* parent) {
  const size_t n = static_cast<size_t>(grid.nx()) * static_cast<size_t>(grid.ny());
  dist->assign(n, kInf);
  parent->assign(n, -1);
  if (!grid.free(start.x(), start.y())) return;
  using Entry = std::pair<double, int32_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  const auto s = static_cast<int32_t>(grid.index(start.x(), start.y()));
  (*dist)[static_cast<size_t>(s)] = 0.0;
  open.push({0.0, s});
  while (!open.empty()) {
    const auto [d, c] = open.top();
    open.pop();
    if (d > (*dist)[static_cast<size_t>(c)]) continue;
    if (c == goal) return;
    const int i = c % grid.nx(), j = c / grid.nx();
    for (const Move& m : kMoves) {
      if (!can_move(grid, i, j, m)) continue;
      const size_t next = grid.index(i + m.di, j + m.dj);
      if (d + m.cost < (*dist)[next]) {
        (*dist)[next] = d + m.cost;
        (*parent)[next] = c;
        open.push({d + m.cost, static_cast<int32_t>(next)});
      }
    }
  }
}

}  // namespace

std::optional<std::vector<Eigen::Vector2i>> astar(const OccupancyGrid& grid,
                                                  const Eigen::Vector2i& start,
                                                  const Eigen::Vector2i& goal) {
  if (!grid.free(start.x(), start.y()) || !grid.free(goal.x(), goal.y())) return std::nullopt;
  const size_t n = static_cast<size_t>(grid.nx()) * static_cast<size_t>(grid.ny());
  std::vector<double> g(n, kInf);
  std::vector<int32_t> parent(n, -1);
  std::vector<uint8_t> closed(n, 0);
  // Octile distance in cells: the exact cost on an empty grid, so it never overestimates, and it
  // changes by at most the step cost between neighbours, so it is consistent and a settled cell
  // never reopens.
  const auto heuristic = [&](int i, int j) {
    const int dx = std::abs(i - goal.x()), dy = std::abs(j - goal.y());
    return static_cast<double>(std::max(dx, dy) - std::min(dx, dy)) +
           kSqrt2 * static_cast<double>(std::min(dx, dy));
  };
  struct Entry {
    double f, g;
    int32_t cell;
  };
  // Heap order: lowest f first; among equal f the deepest (largest g) first, which heads
  // straight for the goal across plateaus; then the lowest cell index, so the result never
  // depends on the heap's internal layout.
  const auto worse = [](const Entry& a, const Entry& b) {
    if (a.f != b.f) return a.f > b.f;
    if (a.g != b.g) return a.g < b.g;
    return a.cell > b.cell;
  };
  std::vector<Entry> heap;
  const auto s = static_cast<int32_t>(grid.index(start.x(), start.y()));
  const auto t = static_cast<int32_t>(grid.index(goal.x(), goal.y()));
  g[static_cast<size_t>(s)] = 0.0;
  heap.push_back({heuristic(start.x(), start.y()), 0.0, s});
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end(), worse);
    const Entry e = heap.back();
    heap.pop_back();
    const auto c = static_cast<size_t>(e.cell);
    if (closed[c] != 0) continue;
    closed[c] = 1;
    if (e.cell == t) return trace_back(grid, parent, t);
    const int i = e.cell % grid.nx(), j = e.cell / grid.nx();
    for (const Move& m : kMoves) {
      if (!can_move(grid, i, j, m)) continue;
      const size_t next = grid.index(i + m.di, j + m.dj);
      if (closed[next] != 0) continue;
      const double ng = e.g + m.cost;
      if (ng < g[next]) {
        g[next] = ng;
        parent[next] = e.cell;
        heap.push_back({ng + heuristic(i + m.di, j + m.dj), ng, static_cast<int32_t>(next)});
        std::push_heap(heap.begin(), heap.end(), worse);
      }
    }
  }
  return std::nullopt;
}

std::optional<std::vector<Eigen::Vector2i>> dijkstra(const OccupancyGrid& grid,
                                                     const Eigen::Vector2i& start,
                                                     const Eigen::Vector2i& goal) {
  if (!grid.free(start.x(), start.y()) || !grid.free(goal.x(), goal.y())) return std::nullopt;
  const auto t = static_cast<int32_t>(grid.index(goal.x(), goal.y()));
  std::vector<double> dist;
  std::vector<int32_t> parent;
  dijkstra_search(grid, start, t, &dist, &parent);
  if (dist[static_cast<size_t>(t)] == kInf) return std::nullopt;
  return trace_back(grid, parent, t);
}

float cell_path_cost(const OccupancyGrid& grid, const std::vector<Eigen::Vector2i>& cells) {
  double cost = 0.0;
  for (size_t k = 1; k < cells.size(); ++k) {
    const Eigen::Vector2i d = cells[k] - cells[k - 1];
    cost += std::hypot(static_cast<double>(d.x()), static_cast<double>(d.y()));
  }
  return static_cast<float>(cost * grid.cell());
}

DistanceField distance_field(const OccupancyGrid& grid, const Eigen::Vector2i& start) {
  DistanceField field;
  field.nx = grid.nx();
  field.ny = grid.ny();
  std::vector<double> dist;
  std::vector<int32_t> parent;
  dijkstra_search(grid, start, -1, &dist, &parent);
  field.distance.resize(dist.size());
  for (size_t c = 0; c < dist.size(); ++c) {
    field.distance[c] = static_cast<float>(dist[c] * grid.cell());
  }
  return field;
}

Path smooth_path(const OccupancyGrid& grid, const std::vector<Eigen::Vector2i>& cells,
                 const Eigen::Vector2f& start, const Eigen::Vector2f& goal) {
  Path path;
  if (cells.empty()) return path;
  std::vector<Eigen::Vector2f> raw;
  raw.reserve(std::max<size_t>(cells.size(), 2));
  raw.push_back(start);
  for (size_t k = 1; k + 1 < cells.size(); ++k)
    raw.push_back(grid.centre(cells[k].x(), cells[k].y()));
  raw.push_back(goal);
  path.points.push_back(raw.front());
  size_t anchor = 0;
  while (anchor + 1 < raw.size()) {
    // The next raw point is always taken, even where rounding at an exact start or goal makes
    // its segment fail the check: the cell path itself is a valid move there.
    size_t next = anchor + 1;
    while (next + 1 < raw.size() && grid.segment_free(raw[anchor], raw[next + 1])) ++next;
    path.points.push_back(raw[next]);
    anchor = next;
  }
  path.length = polyline_length(path.points);
  return path;
}

std::optional<Path> plan_path(const OccupancyGrid& grid, const Eigen::Vector2f& start,
                              const Eigen::Vector2f& goal) {
  const std::optional<std::vector<Eigen::Vector2i>> cells =
      astar(grid, grid.cell_of(start), grid.cell_of(goal));
  if (!cells) return std::nullopt;
  return smooth_path(grid, *cells, start, goal);
}

float polyline_length(const std::vector<Eigen::Vector2f>& points) {
  double length = 0.0;
  for (size_t k = 1; k < points.size(); ++k) {
    length += static_cast<double>((points[k] - points[k - 1]).norm());
  }
  return static_cast<float>(length);
}

std::vector<int32_t> connected_regions(const OccupancyGrid& grid) {
  std::vector<int32_t> label(static_cast<size_t>(grid.nx()) * grid.ny(), -1);
  std::vector<Eigen::Vector2i> stack;
  int32_t next = 0;
  for (int j = 0; j < grid.ny(); ++j)
    for (int i = 0; i < grid.nx(); ++i) {
      if (!grid.free(i, j) || label[grid.index(i, j)] >= 0) continue;
      // Flood fill with the search's moves; they are symmetric, so regions are well defined.
      label[grid.index(i, j)] = next;
      stack.assign(1, {i, j});
      while (!stack.empty()) {
        const Eigen::Vector2i c = stack.back();
        stack.pop_back();
        for (const Move& m : kMoves) {
          if (!can_move(grid, c.x(), c.y(), m)) continue;
          int32_t& l = label[grid.index(c.x() + m.di, c.y() + m.dj)];
          if (l < 0) {
            l = next;
            stack.emplace_back(c.x() + m.di, c.y() + m.dj);
          }
        }
      }
      ++next;
    }
  return label;
}

std::optional<Eigen::Vector2f> nearest_free(const OccupancyGrid& grid, const Eigen::Vector2f& p,
                                            float reach) {
  if (grid.free_at(p)) return p;
  const Eigen::Vector2i c = grid.cell_of(p);
  const int cells = static_cast<int>(std::ceil(reach / grid.cell()));
  std::optional<Eigen::Vector2f> best;
  float best_distance = std::numeric_limits<float>::infinity();
  for (int j = c.y() - cells; j <= c.y() + cells; ++j)
    for (int i = c.x() - cells; i <= c.x() + cells; ++i) {
      const float d = (grid.centre(i, j) - p).norm();
      if (grid.free(i, j) && d < best_distance) {
        best = grid.centre(i, j);
        best_distance = d;
      }
    }
  return best;
}

}  // namespace skytopia::nav
