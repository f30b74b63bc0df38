# The server layer, one target per folder (docs/architecture.md has the picture):
#   dds/      skytopia_dds      Cyclone DDS: messages, the remote vehicle, the sim-node
#   agents/   skytopia_agents   the agents by name, eval runs, DDS workers: the one place that
#                               links the policy and the baselines
#   foxglove/ skytopia_foxglove what Foxglove sees of a flight: its channels and schemas, and the
#                               Foxglove WebSocket protocol's pure parts (no I/O, no station)
#   station/  skytopia_station  the ground station: flights, recorder, HTTP and WebSocket; it is
#                               handed its agents (eval::AgentRoster), so it links no policy code
#   mcap/     skytopia_mcap     MCAP files: the format's writer, the Foxglove channels of a
#                               flight, and recorded episodes exported on them
#   cli/      skytopia_cli      one <verb>_command.cpp per verb of the binary
# and main.cpp, which registers the verbs.
add_subdirectory(dds)
add_subdirectory(agents)
add_subdirectory(foxglove)
add_subdirectory(station)
add_subdirectory(mcap)
add_subdirectory(cli)

add_executable(skytopia main.cpp)
target_compile_definitions(skytopia PRIVATE SKYTOPIA_VERSION="${PROJECT_VERSION}")
target_link_libraries(skytopia PRIVATE skytopia_cli)
