#include "policy/subgoal_vectors.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "engine/core/error.h"

namespace skytopia::policy {
namespace {

constexpr int kGoal = eval::demo_column("gx");      // the body-frame goal vector, 3 columns
constexpr int kAttitude = eval::demo_column("qw");  // w, x, y, z

Eigen::Quaternionf attitude_at(const eval::FlightSteps& s, int row) {
  return Eigen::Quaternionf(s.at(row, kAttitude), s.at(row, kAttitude + 1),
                            s.at(row, kAttitude + 2), s.at(row, kAttitude + 3))
      .normalized();
}

Eigen::Vector3f goal_in_world(const eval::FlightSteps& s, int row) {
  return attitude_at(s, row) *
         Eigen::Vector3f(s.at(row, kGoal), s.at(row, kGoal + 1), s.at(row, kGoal + 2));
}

}  // namespace

std::vector<float> subgoal_vectors(const eval::FlightSteps& steps, float ahead) {
  const int rows = steps.rows;
  std::vector<float> out(static_cast<size_t>(rows) * 3);
  if (rows == 0) return out;
  const int x = eval::demo_column("x"), y = eval::demo_column("y");
  std::vector<Eigen::Vector2f> p(rows);
  std::vector<float> arc(rows, 0.f);  // path length from row 0
  for (int t = 0; t < rows; ++t) {
    p[t] = {steps.at(t, x), steps.at(t, y)};
    if (t > 0) arc[t] = arc[t - 1] + (p[t] - p[t - 1]).norm();
  }
  const Eigen::Vector2f goal(steps.at(rows - 1, eval::demo_column("goal_x")),
                             steps.at(rows - 1, eval::demo_column("goal_y")));
  const float beyond = (goal - p[rows - 1]).norm();  // from the last row on to the goal
  int u = 0;
  for (int t = 0; t < rows; ++t) {
    u = std::max(u, t);
    while (u < rows && arc[u] - arc[t] < ahead) ++u;
    const Eigen::Vector2f to = (u < rows ? p[u] : goal) - p[t];
    Eigen::Vector3f world = goal_in_world(steps, t);
    const float remaining = arc[rows - 1] - arc[t] + beyond;
    if (to.norm() > 1e-3f) world.head<2>() = to * (std::max(to.norm(), remaining) / to.norm());
    const Eigen::Vector3f body = attitude_at(steps, t).conjugate() * world;
    for (int i = 0; i < 3; ++i) out[static_cast<size_t>(t) * 3 + i] = body[i];
  }
  return out;
}

eval::FlightSteps with_goal_vectors(eval::FlightSteps steps, const std::vector<float>& vectors) {
  SKY_DEMAND(vectors.size() == static_cast<size_t>(steps.rows) * 3);
  for (int t = 0; t < steps.rows; ++t)
    for (int i = 0; i < 3; ++i)
      steps.values[static_cast<size_t>(t) * eval::kDemoColumns + kGoal + i] =
          vectors[static_cast<size_t>(t) * 3 + i];
  return steps;
}

}  // namespace skytopia::policy
