# skytopia::policy::baselines: the paper's baselines, trained by policy's loop on the same data and
# flown through the same eval::Agent. baselines.h is torch-free; the networks are not.
add_library(skytopia_baselines STATIC
  baselines.cpp
  network.cpp
  bc.cpp
  act.cpp
  navmorph.cpp
  nomad.cpp
  nwm.cpp
  vint.cpp
)
target_link_libraries(skytopia_baselines PUBLIC skytopia_policy PRIVATE skytopia_nav)
set_target_properties(skytopia_baselines PROPERTIES
  UNITY_BUILD ${SKYTOPIA_UNITY_TORCH} UNITY_BUILD_BATCH_SIZE 0)
