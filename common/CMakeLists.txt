# Shared by actor and learner: status values, RNG, JSON lines, config files, parallel loops,
# and the DDS layer (RAII wrappers, QoS, codecs, transition ingest, weights publisher).
set(LOOPBACK_XML_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/common/dds_loopback_xml.h)
add_custom_command(
  OUTPUT ${LOOPBACK_XML_HEADER}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${PROJECT_SOURCE_DIR}/deploy/dds/loopback.xml
          -DOUTPUT=${LOOPBACK_XML_HEADER} -DNAME=kLoopbackXml
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_text.cmake
  DEPENDS ${PROJECT_SOURCE_DIR}/deploy/dds/loopback.xml ${CMAKE_CURRENT_SOURCE_DIR}/embed_text.cmake
  COMMENT "Embedding deploy/dds/loopback.xml")

add_library(flotilla_common STATIC
  json_line.cc parallel_for.cc textproto.cc ${LOOPBACK_XML_HEADER}
  dds.cc dds_topics.cc transition_codec.cc policy_codec.cc transition_ingest.cc
  weights_publisher.cc experiment.cc stop_signal.cc subprocess.cc policy_file.cc atomic_file.cc)
target_include_directories(flotilla_common PUBLIC ${PROJECT_SOURCE_DIR}
                           PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(flotilla_common PUBLIC flotilla_idl flotilla_msgs protobuf::libprotobuf
                      Threads::Threads)
target_compile_options(flotilla_common PRIVATE ${FLOTILLA_WARNINGS})
