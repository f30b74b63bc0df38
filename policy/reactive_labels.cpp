#include "policy/reactive_labels.h"

#include <cmath>

#include "engine/nav/reactive_agent.h"

namespace skytopia::policy {

std::array<float, 3> reactive_label(const render::Frame& view, const eval::FlightSteps& steps,
                                    int row, bool goal) {
  nav::ReactiveOptions options;  // the runner's camera, scaled to the view's size
  options.stride = 1;
  constexpr int kGoal = eval::demo_column("gx"), kQw = eval::demo_column("qw");
  const Eigen::Quaternionf attitude(steps.at(row, kQw), steps.at(row, kQw + 1),
                                    steps.at(row, kQw + 2), steps.at(row, kQw + 3));
  std::optional<Eigen::Vector2f> g;
  if (goal) g = Eigen::Vector2f(steps.at(row, kGoal), steps.at(row, kGoal + 1));
  const physics::Command c =
      nav::reactive_command(nav::obstacle_points(view, attitude, options), g,
                            std::atan(options.camera.tan_half_fov_x()), options);
  return {c.vx, c.vy, c.yaw_rate};
}

render::Frame depth_view_from_units(const float* unit, int size) {
  render::Frame view = render::Frame::sized(size, size, true, false);
  for (size_t p = 0; p < view.depth.size(); ++p)
    view.depth[p] = unit[p] > 0.99f ? 0.f : std::expm1(unit[p] * std::log1p(25.5f));
  return view;
}

std::vector<float> reactive_labels(const uint8_t* depth, int size, const eval::FlightSteps& steps) {
  render::Frame view = render::Frame::sized(size, size, true, false);
  std::vector<float> out;
  out.reserve(static_cast<size_t>(steps.rows) * 6);
  for (int row = 0; row < steps.rows; ++row) {
    const uint8_t* plane = depth + static_cast<size_t>(row) * size * size;
    for (size_t p = 0; p < view.depth.size(); ++p)
      view.depth[p] = plane[p] == 255 ? 0.f : plane[p] / 10.f;  // the sky, or far: nothing
    for (bool goal : {true, false}) {
      const std::array<float, 3> c = reactive_label(view, steps, row, goal);
      out.insert(out.end(), c.begin(), c.end());
    }
  }
  return out;
}

}  // namespace skytopia::policy
