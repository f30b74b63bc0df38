# skytopia::server::cli: the verbs of the `skytopia` binary, one <verb>_command.cpp each
# (commands.h lists them); each parses its flags, calls the libraries and prints.
add_library(skytopia_cli STATIC
  args.cpp
  progress.cpp
  stop_signal.cpp
  benchmarks.cpp
  scene_command.cpp
  scene_render.cpp
  episodes_command.cpp
  eval_command.cpp
  collect_command.cpp
  serve_command.cpp
  export_command.cpp
  train_command.cpp
  pretrain_encoder_command.cpp
  train_depth_command.cpp
  bench_command.cpp
  probe_command.cpp
  sim_node_command.cpp
  worker_command.cpp
)
# Where the frozen benchmarks, the shipped configs and the built web client are.
set_source_files_properties(benchmarks.cpp scene_render.cpp PROPERTIES COMPILE_DEFINITIONS
  "SKYTOPIA_ASSETS_DIR=\"${PROJECT_SOURCE_DIR}/assets\"")
set_source_files_properties(train_command.cpp pretrain_encoder_command.cpp bench_command.cpp
  PROPERTIES COMPILE_DEFINITIONS "SKYTOPIA_POLICY_CONFIGS=\"${PROJECT_SOURCE_DIR}/policy/configs\"")
set_source_files_properties(serve_command.cpp PROPERTIES COMPILE_DEFINITIONS
  "SKYTOPIA_WEB_DIR=\"${PROJECT_SOURCE_DIR}/web/dist\";SKYTOPIA_VERSION=\"${PROJECT_VERSION}\"")
target_link_libraries(skytopia_cli
  PUBLIC skytopia_agents skytopia_station skytopia_mcap skytopia_dds skytopia_policy
         skytopia_baselines skytopia_scene skytopia_render skytopia_physics skytopia_eval skytopia_nav
         CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)
