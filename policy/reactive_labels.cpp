#include "policy/reactive_labels.h"

#include <cmath>

#include "engine/nav/reactive_agent.h"

namespace skytopia::policy {

std::vector<float> reactive_labels(const uint8_t* depth, int size, const eval::FlightSteps& steps) {
  nav::ReactiveOptions options;  // the runner's camera, scaled to the stored size
  options.stride = 1;
  const float half_fov = std::atan(options.camera.tan_half_fov_x());
  constexpr int kGoal = eval::demo_column("gx"), kQw = eval::demo_column("qw");
  render::Frame view = render::Frame::sized(size, size, true, false);
  std::vector<float> out;
  out.reserve(static_cast<size_t>(steps.rows) * 6);
  for (int row = 0; row < steps.rows; ++row) {
    const uint8_t* plane = depth + static_cast<size_t>(row) * size * size;
    for (size_t p = 0; p < view.depth.size(); ++p)
      view.depth[p] = plane[p] == 255 ? 0.f : plane[p] / 10.f;  // the sky, or far: nothing
    const Eigen::Quaternionf attitude(steps.at(row, kQw), steps.at(row, kQw + 1),
                                      steps.at(row, kQw + 2), steps.at(row, kQw + 3));
    const std::vector<Eigen::Vector2f> points = nav::obstacle_points(view, attitude, options);
    const Eigen::Vector2f goal(steps.at(row, kGoal), steps.at(row, kGoal + 1));
    for (const std::optional<Eigen::Vector2f>& g :
         {std::optional(goal), std::optional<Eigen::Vector2f>()}) {
      const physics::Command c = nav::reactive_command(points, g, half_fov, options);
      out.insert(out.end(), {c.vx, c.vy, c.yaw_rate});
    }
  }
  return out;
}

}  // namespace skytopia::policy
