#include "common/dds/topics.h"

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

std::string AllShardsPrefix(const std::string& run) { return run + "/shard-"; }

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

std::string ShardPartition(const std::string& run, int shard, int shards) {
  return shards <= 1 ? run : AllShardsPrefix(run) + std::to_string(shard);
}

std::string AllShardsPattern(const std::string& run) { return AllShardsPrefix(run) + "*"; }

Result<Entity> MakeTopic(const Domain& domain, const dds_topic_descriptor_t* desc,
                         const char* name) {
  return Make(dds_create_topic(domain.participant(), desc, name, nullptr, nullptr),
              "dds_create_topic");
}

Result<Entity> MakeWriter(const Entity& publisher, const Entity& topic, dds_qos_t* qos) {
  const dds_entity_t e = dds_create_writer(publisher.get(), topic.get(), qos, nullptr);
  dds_delete_qos(qos);
  return Make(e, "dds_create_writer");
}

Status WriteNow(const Endpoint& writer, const void* sample, const char* what) {
  if (Status s = Check(dds_write(writer.endpoint.get(), sample), what); !s.ok()) return s;
  dds_write_flush(writer.endpoint.get());
  return Status::Ok();
}

Result<Endpoint> OpenWriter(const Domain& domain, const std::string& run,
                            const dds_topic_descriptor_t* desc, const char* topic, dds_qos_t* qos) {
  Endpoint e;
  auto pub = RunPublisher(domain, run);
  auto t = MakeTopic(domain, desc, topic);
  if (!pub.ok() || !t.ok()) {
    dds_delete_qos(qos);
    return pub.ok() ? t.status() : pub.status();
  }
  e.group = std::move(pub).value();
  e.topic = std::move(t).value();
  auto w = MakeWriter(e.group, e.topic, qos);
  if (!w.ok()) return w.status();
  e.endpoint = std::move(w).value();
  return e;
}

Result<Endpoint> OpenReader(const Domain& domain, const std::string& run,
                            const dds_topic_descriptor_t* desc, const char* topic, dds_qos_t* qos,
                            const dds_listener_t* listener) {
  return OpenReader(domain, std::vector<std::string>{run}, desc, topic, qos, listener);
}

Result<Endpoint> OpenReader(const Domain& domain, const std::vector<std::string>& partitions,
                            const dds_topic_descriptor_t* desc, const char* topic, dds_qos_t* qos,
                            const dds_listener_t* listener) {
  Endpoint e;
  std::vector<const char*> names;
  for (const std::string& p : partitions) names.push_back(p.c_str());
  dds_qos_t* pq = dds_create_qos();
  dds_qset_partition(pq, static_cast<uint32_t>(names.size()), names.data());
  auto sub =
      Make(dds_create_subscriber(domain.participant(), pq, nullptr), "dds_create_subscriber");
  dds_delete_qos(pq);
  auto t = MakeTopic(domain, desc, topic);
  if (!sub.ok() || !t.ok()) {
    dds_delete_qos(qos);
    return sub.ok() ? t.status() : sub.status();
  }
  e.group = std::move(sub).value();
  e.topic = std::move(t).value();
  const dds_entity_t r = dds_create_reader(e.group.get(), e.topic.get(), qos, listener);
  dds_delete_qos(qos);
  auto made = Make(r, "dds_create_reader");
  if (!made.ok()) return made.status();
  e.endpoint = std::move(made).value();
  return e;
}

}  // namespace flotilla::dds
