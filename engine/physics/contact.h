// Collision and out-of-bounds tests for the drone's body against a scene.
//
//   physics::Contact c = physics::check_contact(scene.sdf, scene.spec.bounds, p, params.radius);
//   if (c == physics::Contact::kCollision) ...
//
// Collision: the SDF at the body centre is below the body radius. Out of bounds: the centre has
// left the scene's bounds. Collision wins when both hold.
#pragma once

#include <Eigen/Core>

#include "engine/scene/aabb.h"
#include "engine/scene/sdf.h"

namespace skytopia::physics {

enum class Contact { kNone, kCollision, kOutOfBounds };

inline Contact check_contact(const scene::Sdf& sdf, const scene::Aabb& bounds,
                             const Eigen::Vector3f& p, float radius) {
  if (sdf.value(p) < radius) return Contact::kCollision;
  if (!bounds.contains(p)) return Contact::kOutOfBounds;
  return Contact::kNone;
}

}  // namespace skytopia::physics
