# Protobuf schemas: scenario, experiment and job files, exported policies, checkpoint manifests.
add_library(flotilla_idl STATIC options.proto scenario.proto experiment.proto policy.proto checkpoint.proto
  job.proto)
protobuf_generate(TARGET flotilla_idl LANGUAGE cpp)
target_include_directories(flotilla_idl PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/..)
target_link_libraries(flotilla_idl PUBLIC protobuf::libprotobuf)

# DDS topic types: idlc generates C (compiled as C99) with headers usable from C++17.
idlc_generate(TARGET flotilla_msgs_gen FILES messages.idl WARNINGS no-implicit-extensibility)
add_library(flotilla_msgs STATIC)
target_link_libraries(flotilla_msgs PUBLIC flotilla_msgs_gen CycloneDDS::ddsc)
