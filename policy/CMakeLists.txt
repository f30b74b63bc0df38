# skytopia::policy: the Skytopia policy in libtorch (model, objective, training, deployed inference)
# and its data pipeline; the baselines (baselines/) train through the same loop. Only the model's
# own sources include torch headers. The plain C++ part (configs, datasets, FLOPs, a checkpoint's
# meta and sidecar) is skytopia_policy_files, which the command line compiles against without
# torch and the fuzz build (SKYTOPIA_FUZZ, which has no torch) links alone.
add_library(skytopia_policy_files STATIC
  config.cpp
  dataset.cpp
  flops.cpp
  checkpoint_meta.cpp
  reactive_labels.cpp
  subgoal_vectors.cpp
)
target_link_libraries(skytopia_policy_files
  PUBLIC skytopia_core skytopia_eval skytopia_nav skytopia_render nlohmann_json::nlohmann_json)
if(SKYTOPIA_FUZZ)
  return()
endif()

add_library(skytopia_policy STATIC
  model.cpp
  flow_matching.cpp
  objective.cpp
  checkpoint.cpp
  deployed.cpp
  trainer.cpp
  skytopia_learner.cpp
  skytopia_agent.cpp
  policy_bench.cpp
  probes.cpp
  encoder_pretraining.cpp
  depth_net.cpp
  depth_training.cpp
  mono_depth_agent.cpp
  guided_agent.cpp
  optical_flow.cpp
  threads.cpp
)
target_link_libraries(skytopia_policy
  PUBLIC skytopia_policy_files ${TORCH_LIBRARIES} ${CMAKE_DL_LIBS})
# Torch's flags carry -D_GLIBCXX_USE_CXX11_ABI; keep its include path as a system one so its
# headers do not trip our warnings.
target_include_directories(skytopia_policy SYSTEM PUBLIC ${TORCH_INCLUDE_DIRS})
set_target_properties(skytopia_policy PROPERTIES
  UNITY_BUILD ${SKYTOPIA_UNITY_TORCH} UNITY_BUILD_BATCH_SIZE 0)
