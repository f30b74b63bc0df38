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
  # scene folders
  scene_spec.cpp
  scene_folder.cpp
  scene_import.cpp
  scene_generator.cpp
  # io
  file_io.cpp
  ply_format.cpp
  gaussian_ply.cpp
  splat_reader.cpp
  gaussian_io.cpp
  mesh_io.cpp
  # procedural
  catalogue.cpp
  procedural/mesh_builder.cpp
  procedural/texture.cpp
  procedural/surface_sampler.cpp
  procedural/lighting.cpp
  procedural/sky.cpp
  procedural/navigable.cpp
  procedural/layout.cpp
  procedural/indoor.cpp
  procedural/urban.cpp
  procedural/vegetation.cpp
  procedural/procedural.cpp
)
target_link_libraries(skytopia_scene
  PUBLIC skytopia_core Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json Threads::Threads)
