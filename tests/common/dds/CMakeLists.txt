flotilla_test(dds_unit_test
  SOURCES weights_codec_test.cc send_queue_test.cc sequence_tracker_test.cc weights_inbox_test.cc
          cluster_config_test.cc latency_histogram_test.cc security_identity_test.cc
  LIBS flotilla_dds flotilla_policy flotilla_test_support)
flotilla_test(dds_test
  SOURCES transition_ingest_test.cc loopback_only_test.cc learner_status_test.cc
          transition_sender_test.cc
  LIBS flotilla_dds flotilla_policy flotilla_test_support
  LABELS dds)
