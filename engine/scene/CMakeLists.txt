# skytopia::scene: Gaussian clouds, collision meshes, SDFs, scene folders, loaders, procedural families
# and the scene catalogue.
add_library(skytopia_scene
  # data
  gaussian_cloud.cpp
  collision_mesh.cpp
  # sdf
  sdf.cpp
  distance_transform.cpp
  sdf_from_mesh.cpp
  sdf_from_gaussians.cpp
  # io
  # procedural
)
target_link_libraries(skytopia_scene
  PUBLIC skytopia_core Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json Threads::Threads)
