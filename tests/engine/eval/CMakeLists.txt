# Tests for skytopia::eval.
set(eval_libs skytopia_eval)
sky_test(metrics_test SOURCES metrics_test.cpp LIBS ${eval_libs} LABELS unit)
sky_test(episode_test SOURCES episode_test.cpp LIBS ${eval_libs} LABELS unit)
sky_test(episode_runner_test SOURCES episode_runner_test.cpp LIBS ${eval_libs} LABELS unit)
sky_test(perturbation_test SOURCES perturbation_test.cpp LIBS ${eval_libs} LABELS unit)
sky_test(results_table_test SOURCES results_table_test.cpp LIBS ${eval_libs} LABELS unit)
sky_test(demonstrations_test SOURCES demonstrations_test.cpp LIBS ${eval_libs} LABELS unit)
sky_test(goal_follower_test SOURCES goal_follower_test.cpp LIBS ${eval_libs} LABELS unit)
