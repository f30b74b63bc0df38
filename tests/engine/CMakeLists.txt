add_subdirectory(scene)
add_subdirectory(render)
add_subdirectory(physics)
add_subdirectory(eval)
