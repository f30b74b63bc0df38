# The web client's tests. web_unit: its pure logic (web/src/*.test.ts) under Vitest. web_mcap_read:
# `skytopia export` files read back with @mcap/core. web_foxglove_live: serve's live Foxglove
# endpoint through @foxglove/ws-protocol's client. web_e2e: web/e2e/station.e2e.mjs starts
# `skytopia serve`, drives Debian's Chromium with playwright-core through a flight, a replay and a
# comparison, and saves screenshots in e2e/ of the build folder for a person to look at; labelled
# slow, so the sanitizer pass leaves it out. All need web's node_modules, and web_e2e the built
# client (scripts/build_web.sh makes both).
find_program(NODE_EXECUTABLE node)
if(NODE_EXECUTABLE)
  add_test(NAME web_unit COMMAND ${NODE_EXECUTABLE} node_modules/vitest/vitest.mjs run
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/web)
  set_tests_properties(web_unit PROPERTIES LABELS unit)
  add_test(NAME web_e2e
    COMMAND ${NODE_EXECUTABLE} ${PROJECT_SOURCE_DIR}/web/e2e/station.e2e.mjs
            --bin $<TARGET_FILE:skytopia> --out ${CMAKE_BINARY_DIR}/e2e)
  set_tests_properties(web_e2e PROPERTIES LABELS "e2e;slow" TIMEOUT 900
    ENVIRONMENT "SKYTOPIA_CACHE_DIR=${CMAKE_BINARY_DIR}/e2e/cache")
  # web/e2e/mcap_read.mjs: `skytopia export` of make_sample_db's recordings read back with
  # @mcap/core, Foxglove's MCAP library.
  add_test(NAME web_mcap_read
    COMMAND ${NODE_EXECUTABLE} e2e/mcap_read.mjs --bin $<TARGET_FILE:skytopia>
            --make-db $<TARGET_FILE:make_sample_db>
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/web)
  set_tests_properties(web_mcap_read PROPERTIES LABELS integration)
  # web/e2e/foxglove_live.mjs: `skytopia serve`'s live Foxglove endpoint through
  # @foxglove/ws-protocol's FoxgloveClient, with both subprotocols: the advertised channels, a
  # flight's first /camera message decoded to a JPEG, and statuses for bad input.
  add_test(NAME web_foxglove_live
    COMMAND ${NODE_EXECUTABLE} e2e/foxglove_live.mjs --bin $<TARGET_FILE:skytopia>
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/web)
  set_tests_properties(web_foxglove_live PROPERTIES LABELS integration TIMEOUT 300
    ENVIRONMENT "SKYTOPIA_CACHE_DIR=${CMAKE_BINARY_DIR}/e2e/cache")
else()
  message(WARNING "node not found: the web tests are left out (scripts/setup.sh installs it)")
endif()
