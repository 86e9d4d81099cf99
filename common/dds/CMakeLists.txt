# The transport: RAII wrappers, QoS, codecs, and both ends of every topic side by side.
# Embeds the text of deploy/<file> as the constant `name` in generated/common/dds/<header>,
# and sets <var> to the header's path.
function(flotilla_embed var file name header)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/generated/common/dds/${header})
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -DINPUT=${PROJECT_SOURCE_DIR}/deploy/${file} -DOUTPUT=${out}
            -DNAME=${name} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_text.cmake
    DEPENDS ${PROJECT_SOURCE_DIR}/deploy/${file} ${CMAKE_CURRENT_SOURCE_DIR}/embed_text.cmake
    COMMENT "Embedding deploy/${file}")
  set(${var} ${out} PARENT_SCOPE)
endfunction()
flotilla_embed(LOOPBACK_XML_HEADER dds/loopback.xml kLoopbackXml loopback_xml.h)
flotilla_embed(CLUSTER_XML_HEADER k8s/cluster.xml kClusterXml cluster_xml.h)

add_library(flotilla_dds STATIC
  ${LOOPBACK_XML_HEADER} ${CLUSTER_XML_HEADER} actor_status.cc cluster_config.cc domain.cc learner_status.cc send_queue.cc
  security.cc sequence_tracker.cc topics.cc transition_codec.cc transition_ingest.cc transition_sender.cc
  weights_client.cc weights_codec.cc weights_publisher.cc)
target_include_directories(flotilla_dds PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(flotilla_dds PUBLIC flotilla_common flotilla_msgs PRIVATE OpenSSL::Crypto)
target_compile_options(flotilla_dds PRIVATE ${FLOTILLA_WARNINGS})
