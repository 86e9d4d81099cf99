# The base both sides share: status and errors, logging, RNG streams, config loading and
# validation, atomic files, parallel loops, subprocesses, signals. No DDS (that is dds/).
add_library(flotilla_common STATIC
  atomic_file.cc exit_deadline.cc experiment.cc log.cc parallel_for.cc policy_structure.cc stats.cc
  stop_signal.cc
  subprocess.cc
  textproto.cc windowed_rate.cc)
target_include_directories(flotilla_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_common PUBLIC flotilla_idl protobuf::libprotobuf spdlog::spdlog
                      Threads::Threads)
target_compile_options(flotilla_common PRIVATE ${FLOTILLA_WARNINGS})

add_subdirectory(dds)
