#include "common/dds_topics.h"

namespace flotilla::dds {
namespace {

dds_qos_t* ReliableLiveliness(int max_blocking_ms) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(max_blocking_ms));
  return q;
}

dds_qos_t* PartitionQos(const std::string& run) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_partition1(q, run.c_str());
  return q;
}

}  // namespace

dds_qos_t* TransitionQos(int max_blocking_ms) {
  dds_qos_t* q = ReliableLiveliness(max_blocking_ms);
  dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
  dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, DDS_SECS(1));
  return q;
}

dds_qos_t* WeightsQos() {
  dds_qos_t* q = ReliableLiveliness(1000);
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  return q;
}

dds_qos_t* StatusQos() {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  return q;
}

Result<Entity> RunPublisher(const Domain& domain, const std::string& run) {
  dds_qos_t* q = PartitionQos(run);
  const dds_entity_t e = dds_create_publisher(domain.participant(), q, nullptr);
  dds_delete_qos(q);
  return Make(e, "dds_create_publisher");
}

Result<Entity> RunSubscriber(const Domain& domain, const std::string& run) {
  dds_qos_t* q = PartitionQos(run);
  const dds_entity_t e = dds_create_subscriber(domain.participant(), q, nullptr);
  dds_delete_qos(q);
  return Make(e, "dds_create_subscriber");
}

Result<Entity> MakeTopic(const Domain& domain, const dds_topic_descriptor_t* desc,
                         const char* name) {
  return Make(dds_create_topic(domain.participant(), desc, name, nullptr, nullptr),
              "dds_create_topic");
}

Result<Entity> MakeReader(const Entity& subscriber, const Entity& topic, dds_qos_t* qos) {
  const dds_entity_t e = dds_create_reader(subscriber.get(), topic.get(), qos, nullptr);
  dds_delete_qos(qos);
  return Make(e, "dds_create_reader");
}

Result<Entity> MakeWriter(const Entity& publisher, const Entity& topic, dds_qos_t* qos) {
  const dds_entity_t e = dds_create_writer(publisher.get(), topic.get(), qos, nullptr);
  dds_delete_qos(qos);
  return Make(e, "dds_create_writer");
}

}  // namespace flotilla::dds
