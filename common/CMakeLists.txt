# Shared by actor and learner: status values, RNG, JSON lines, config files, parallel loops.
add_library(flotilla_common STATIC json_line.cc parallel_for.cc textproto.cc)
target_include_directories(flotilla_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_common PUBLIC protobuf::libprotobuf Threads::Threads)
target_compile_options(flotilla_common PRIVATE ${FLOTILLA_WARNINGS})
