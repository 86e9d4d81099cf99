# Protobuf schemas: experiment and scenario configs (later also checkpoints, exported policies).
add_library(flotilla_idl STATIC scenario.proto)
protobuf_generate(TARGET flotilla_idl LANGUAGE cpp)
target_include_directories(flotilla_idl PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/..)
target_link_libraries(flotilla_idl PUBLIC protobuf::libprotobuf)
set_target_properties(flotilla_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)
