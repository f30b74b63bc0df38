add_subdirectory(core)
add_subdirectory(scene)
add_subdirectory(render)
add_subdirectory(physics)
