set(scene_libs skytopia_scene)

sky_test(gaussian_cloud_test SOURCES gaussian_cloud_test.cpp LIBS ${scene_libs} LABELS unit)
sky_test(collision_mesh_test SOURCES collision_mesh_test.cpp LIBS ${scene_libs} LABELS unit)
sky_test(distance_transform_test SOURCES distance_transform_test.cpp LIBS ${scene_libs} LABELS unit)
sky_test(sdf_test SOURCES sdf_test.cpp LIBS ${scene_libs} LABELS unit)
# io
# procedural
