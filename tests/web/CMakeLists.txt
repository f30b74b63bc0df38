# The browser client end to end: web/e2e/station.e2e.mjs starts `skytopia serve`, drives Debian's
# Chromium with playwright-core through a flight, a replay and a comparison, and saves screenshots
# in e2e/ of the build folder for a person to look at. It needs the built client and its
# node_modules (scripts/build_web.sh). Labelled slow, so the sanitizer pass leaves it out.
find_program(NODE_EXECUTABLE node)
if(NODE_EXECUTABLE)
  add_test(NAME web_e2e
    COMMAND ${NODE_EXECUTABLE} ${PROJECT_SOURCE_DIR}/web/e2e/station.e2e.mjs
            --bin $<TARGET_FILE:skytopia> --out ${CMAKE_BINARY_DIR}/e2e)
  set_tests_properties(web_e2e PROPERTIES LABELS "e2e;slow" TIMEOUT 900
    ENVIRONMENT "SKYTOPIA_CACHE_DIR=${CMAKE_BINARY_DIR}/e2e/cache")
else()
  message(WARNING "node not found: the browser test web_e2e is left out (scripts/setup.sh installs it)")
endif()
