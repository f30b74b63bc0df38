# skytopia::server::dds: Cyclone DDS for the ground station. The message types are IDL files that
# idlc compiles at build time: ROS 2's standard messages under ROS 2's DDS type names, and the
# project's own (skytopia_msgs). This library knows DDS and the engine, and runs the sim-node;
# station/ builds the bridge on it and agents/ the evaluation workers.
find_package(CycloneDDS 0.10 REQUIRED)
set(idl_dir ${CMAKE_CURRENT_SOURCE_DIR}/idl)
idlc_generate(TARGET skytopia_dds_types
  FILES ${idl_dir}/builtin_interfaces.idl ${idl_dir}/std_msgs.idl ${idl_dir}/geometry_msgs.idl
        ${idl_dir}/nav_msgs.idl ${idl_dir}/sensor_msgs.idl ${idl_dir}/skytopia_msgs.idl
  INCLUDES ${idl_dir})

# The shipped loopback configuration, built into the binary.
file(READ cyclonedds.xml cyclonedds_xml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS cyclonedds.xml)
configure_file(cyclonedds_xml.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/server/dds/cyclonedds_xml.h @ONLY)

add_library(skytopia_dds STATIC
  dds.cpp
  messages.cpp
  remote_vehicle.cpp
  sim_node.cpp
)
# The generated C sources are compiled into this library alone; its users see the headers.
target_link_libraries(skytopia_dds PRIVATE skytopia_dds_types)
target_include_directories(skytopia_dds PUBLIC ${CMAKE_CURRENT_BINARY_DIR}
                                               ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(skytopia_dds PUBLIC CycloneDDS::ddsc skytopia_eval skytopia_nav skytopia_physics skytopia_render skytopia_scene)
