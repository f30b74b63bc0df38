# Tests for skytopia::policy. Torch suites cost about 17 s a file to compile; they stay few.
sky_test(policy_config_test SOURCES config_test.cpp LIBS skytopia_policy LABELS unit)
target_compile_definitions(policy_config_test PRIVATE
  SKYTOPIA_POLICY_CONFIGS="${PROJECT_SOURCE_DIR}/policy/configs")
sky_test(dataset_test SOURCES dataset_test.cpp LIBS skytopia_policy LABELS unit)
sky_test(policy_model_test SOURCES model_test.cpp LIBS skytopia_policy LABELS unit)
sky_test(flow_matching_test SOURCES flow_matching_test.cpp LIBS skytopia_policy LABELS unit)
sky_test(skytopia_agent_test SOURCES skytopia_agent_test.cpp LIBS skytopia_policy LABELS unit)
sky_test(trainer_test SOURCES trainer_test.cpp LIBS skytopia_policy LABELS integration)
