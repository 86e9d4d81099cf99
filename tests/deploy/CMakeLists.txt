# Multi-host tests in network namespaces this test makes (tools/netns/netns_hosts.h: root and
# `ip`; skipped otherwise), and the cluster files of deploy/.

flotilla_test(cluster_test
  SOURCES cluster_netns_test.cc
  LIBS flotilla_netns flotilla_test_support
  LABELS netns TIMEOUT 400)
add_dependencies(cluster_test flotilla-learner flotilla-actor)

flotilla_test(learner_group_netns_test
  SOURCES learner_group_netns_test.cc
  LIBS flotilla_netns flotilla_test_support nlohmann_json::nlohmann_json
  LABELS netns TIMEOUT 300)
add_dependencies(learner_group_netns_test flotilla-learner flotilla-actor)

flotilla_test(manifests_test
  SOURCES manifests_test.cc
  LIBS flotilla_netns flotilla_test_support yaml-cpp
  LABELS netns TIMEOUT 200)
add_dependencies(manifests_test flotilla-learner flotilla-actor)

flotilla_test(prometheus_test
  SOURCES prometheus_test.cc
  LIBS flotilla_netns flotilla_test_support nlohmann_json::nlohmann_json
  LABELS netns TIMEOUT 200)
add_dependencies(prometheus_test flotilla-learner flotilla-actor)

flotilla_test(security_test
  SOURCES security_test.cc
  LIBS flotilla_dds flotilla_sim flotilla_test_support OpenSSL::Crypto
  LABELS dds TIMEOUT 300)
add_dependencies(security_test flotilla-learner flotilla-actor)

# The short chaos soak (2.5 minutes of training; namespaces, so root): labelled long, not
# netns (a test takes one label), so ctest -LE long skips it.
flotilla_test(soak_test
  SOURCES soak_test.cc
  LIBS flotilla_netns flotilla_test_support nlohmann_json::nlohmann_json
  LABELS long TIMEOUT 480)
add_dependencies(soak_test flotilla flotilla-learner flotilla-actor)
