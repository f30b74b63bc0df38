# skytopia::eval: episodes, the Agent interface, EpisodeRunner, termination rules, metrics, result
# tables, image perturbations, and the training data: recorded flights in shards.
add_library(skytopia_eval
  episode.cpp
  agent.cpp
  metrics.cpp
  perturbation.cpp
  episode_runner.cpp
  vehicle.cpp
  goal_follower.cpp
  results_table.cpp
  tar_archive.cpp
  npy.cpp
  mapped_file.cpp
  demonstrations.cpp
  recorder.cpp
  evaluation.cpp
)
target_link_libraries(skytopia_eval
  PUBLIC skytopia_core skytopia_scene skytopia_physics skytopia_render Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json)
