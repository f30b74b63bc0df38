# Tests for server/, one folder per target as in server/: the Foxglove protocol, the station's
# pieces linked directly, the MCAP export, the DDS transport, and the skytopia binary's verbs as a
# user runs them. background_process.h
# (a child process for the length of a test) is shared by the station's and the CLI's DDS tests.
add_subdirectory(foxglove)
add_subdirectory(station)
add_subdirectory(mcap)
add_subdirectory(dds)
add_subdirectory(cli)
