# Tests for skytopia::policy. Torch suites cost about 20 s a unit to compile; they stay few.
sky_test(policy_config_test SOURCES config_test.cpp LIBS skytopia_policy LABELS unit)
target_compile_definitions(policy_config_test PRIVATE
  SKYTOPIA_POLICY_CONFIGS="${PROJECT_SOURCE_DIR}/policy/configs")
sky_test(threads_test SOURCES threads_test.cpp LIBS skytopia_policy LABELS unit)
sky_test(dataset_test SOURCES dataset_test.cpp LIBS skytopia_policy LABELS unit)
# The torch unit suites share one binary, compiled as one unit (SKYTOPIA_UNITY_TORCH).
sky_test(policy_model_test
  SOURCES model_test.cpp flow_matching_test.cpp skytopia_agent_test.cpp optical_flow_test.cpp
          depth_net_test.cpp
  LIBS skytopia_policy LABELS unit)
set_target_properties(policy_model_test PROPERTIES
  UNITY_BUILD ${SKYTOPIA_UNITY_TORCH} UNITY_BUILD_BATCH_SIZE 0)
sky_test(trainer_test SOURCES trainer_test.cpp LIBS skytopia_policy LABELS integration)
# The baselines: inference and reference checks, and (slow under the sanitizers) the overfit runs.
sky_test(baselines_test SOURCES baselines/baselines_test.cpp LIBS skytopia_baselines skytopia_nav LABELS integration)
sky_test(baselines_training_test SOURCES baselines/baselines_training_test.cpp LIBS skytopia_baselines LABELS integration slow)
