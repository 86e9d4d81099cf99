# The transport: RAII wrappers, QoS, codecs, and both ends of every topic side by side.
set(LOOPBACK_XML_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/common/dds/loopback_xml.h)
add_custom_command(
  OUTPUT ${LOOPBACK_XML_HEADER}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${PROJECT_SOURCE_DIR}/deploy/dds/loopback.xml
          -DOUTPUT=${LOOPBACK_XML_HEADER} -DNAME=kLoopbackXml
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_text.cmake
  DEPENDS ${PROJECT_SOURCE_DIR}/deploy/dds/loopback.xml ${CMAKE_CURRENT_SOURCE_DIR}/embed_text.cmake
  COMMENT "Embedding deploy/dds/loopback.xml")

set(CLUSTER_XML_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/common/dds/cluster_xml.h)
add_custom_command(
  OUTPUT ${CLUSTER_XML_HEADER}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${PROJECT_SOURCE_DIR}/deploy/k8s/cluster.xml
          -DOUTPUT=${CLUSTER_XML_HEADER} -DNAME=kClusterXml
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_text.cmake
  DEPENDS ${PROJECT_SOURCE_DIR}/deploy/k8s/cluster.xml ${CMAKE_CURRENT_SOURCE_DIR}/embed_text.cmake
  COMMENT "Embedding deploy/k8s/cluster.xml")

add_library(flotilla_dds STATIC
  ${LOOPBACK_XML_HEADER} ${CLUSTER_XML_HEADER} actor_status.cc cluster_config.cc domain.cc learner_status.cc send_queue.cc
  sequence_tracker.cc topics.cc transition_codec.cc transition_ingest.cc transition_sender.cc
  weights_client.cc weights_codec.cc weights_publisher.cc)
target_include_directories(flotilla_dds PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(flotilla_dds PUBLIC flotilla_common flotilla_msgs)
target_compile_options(flotilla_dds PRIVATE ${FLOTILLA_WARNINGS})
