#include "server/station/scene_assets.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "engine/nav/episode_plan.h"
#include "engine/nav/planner.h"

namespace skytopia::server::station {

render::MapOptions map_options(const scene::SceneSpec& spec) {
  render::MapOptions o;
  const Eigen::Vector3f size = spec.bounds.max - spec.bounds.min;
  o.metres_per_pixel = std::max(0.05f, std::max(size.x(), size.y()) / kMapMaxPixels);
  o.max_size = kMapMaxPixels;
  return o;
}

std::string map_json(const scene::SceneSpec& spec, const render::TopDownMap& map,
                     const nav::OccupancyGrid& grid, const std::string& image_url) {
  using nlohmann::json;
  const auto v3 = [](const Eigen::Vector3f& v) { return json::array({v.x(), v.y(), v.z()}); };
  const json j = {{"scene", spec.id},
                  {"bounds", {{"min", v3(spec.bounds.min)}, {"max", v3(spec.bounds.max)}}},
                  {"altitude", nav::flight_altitude(spec)},
                  {"image",
                   {{"url", image_url},
                    {"width", map.image.width},
                    {"height", map.image.height},
                    {"north_west", {map.north_west.x(), map.north_west.y()}},
                    {"metres_per_pixel", map.metres_per_pixel}}},
                  {"grid",
                   {{"origin", {grid.origin().x(), grid.origin().y()}},
                    {"cell", grid.cell()},
                    {"nx", grid.nx()},
                    {"ny", grid.ny()},
                    {"region", nav::connected_regions(grid)}}}};
  return j.dump();
}

std::vector<float> decimated_points(const scene::Scene& scene, size_t max_points) {
  const scene::GaussianCloud& g = scene.gaussians;
  std::vector<float> out;
  if (g.size() == 0 || max_points == 0) return out;
  const size_t stride = (g.size() + max_points - 1) / max_points;
  out.reserve(6 * (g.size() / stride + 1));
  for (size_t i = 0; i < g.size(); i += stride) {
    const Eigen::Vector3f p = scene.spec.transform.apply(g.positions[i]);
    const float* dc = g.sh_of(i);
    out.insert(out.end(), {p.x(), p.y(), p.z()});
    for (int c = 0; c < 3; ++c) out.push_back(std::clamp(0.5f + scene::kShC0 * dc[c], 0.f, 1.f));
  }
  return out;
}

std::vector<Eigen::Vector2f> largest_region_cells(const nlohmann::json& map) {
  const nlohmann::json& g = map.at("grid");
  const std::vector<int> region = g.at("region").get<std::vector<int>>();
  std::map<int, size_t> sizes;
  for (int r : region)
    if (r >= 0) ++sizes[r];
  if (sizes.empty()) return {};
  const int largest =
      std::max_element(sizes.begin(), sizes.end(), [](const auto& a, const auto& b) {
        return a.second < b.second;
      })->first;
  const int nx = g.at("nx");
  const float cell = g.at("cell"), x0 = g.at("origin")[0], y0 = g.at("origin")[1];
  std::vector<Eigen::Vector2f> out;
  for (size_t k = 0; k < region.size(); ++k)
    if (region[k] == largest)
      out.emplace_back(x0 + cell * static_cast<float>(k % nx),
                       y0 + cell * static_cast<float>(k / nx));
  return out;
}

}  // namespace skytopia::server::station
