#pragma once

#include <string>
#include <utility>
#include <vector>

#include "common/dds/domain.h"
#include "idl/messages.h"

namespace flotilla::dds {

inline constexpr const char kTransitionsTopic[] = "flotilla_transitions";
inline constexpr const char kWeightsTopic[] = "flotilla_weights";
inline constexpr const char kActorStatusTopic[] = "flotilla_actor_status";
inline constexpr const char kLearnerStatusTopic[] = "flotilla_learner_status";

// Transitions: RELIABLE + KEEP_ALL on both sides (a KEEP_LAST reader silently drops what it
// cannot keep up with), AUTOMATIC liveliness of 1 s so a dead actor is noticed. A KEEP_ALL
// writer blocks under back-pressure for at most `max_blocking_ms`, then times out.
dds_qos_t* TransitionQos(int max_blocking_ms);
// Weights: RELIABLE + TRANSIENT_LOCAL + KEEP_LAST 1: a late joiner gets the newest version.
dds_qos_t* WeightsQos();
// Status: best-effort, keep-last 1 per instance; losing one is harmless.
dds_qos_t* StatusQos();

// The readers and writers of one run live in the partition named after it, so two runs on
// one domain never see each other's data. RunPublisher returns a publisher in it (OpenReader
// makes the subscribers).
Result<Entity> RunPublisher(const Domain& domain, const std::string& run);

// With a data-parallel group of `shards` learners, the transitions and the learner status of
// shard s travel in the partition "RUN/shard-s" (with one learner, the run's own): each rank
// hears only its actors, and they only its acknowledgements and pacing. The weights and the
// actors' statuses stay in the run's partition.
std::string ShardPartition(const std::string& run, int shard, int shards);
// The partition pattern that matches every shard of `run`.
std::string AllShardsPattern(const std::string& run);

// Finds or creates the topic `name` of type `desc` on the domain's participant.
Result<Entity> MakeTopic(const Domain& domain, const dds_topic_descriptor_t* desc,
                         const char* name);

// Creates a writer (on a publisher) with `qos`, which it takes ownership of.
Result<Entity> MakeWriter(const Entity& publisher, const Entity& topic, dds_qos_t* qos);

// A reader or writer of one run's topic with what it hangs off; members are destroyed in
// reverse order (endpoint, topic, then its subscriber or publisher).
struct Endpoint {
  Entity group;  // the run's publisher or subscriber
  Entity topic;
  Entity endpoint;  // the writer or reader
};

// Takes every sample waiting on `reader` (on loan, one at a time: occasional topics are
// small and rare) and calls fn(const T&) for each one that carries data. Returns how many.
template <typename T, typename Fn>
int TakeEach(dds_entity_t reader, Fn&& fn) {
  void* buf[1] = {nullptr};
  dds_sample_info_t info;
  int taken = 0;
  while (dds_take(reader, buf, &info, 1, 1) > 0) {
    if (info.valid_data) {
      fn(*static_cast<const T*>(buf[0]));
      ++taken;
    }
    dds_return_loan(reader, buf, 1);
    buf[0] = nullptr;
  }
  return taken;
}
template <typename T, typename Fn>
int TakeEach(const Endpoint& reader, Fn&& fn) {
  return TakeEach<T>(reader.endpoint.get(), std::forward<Fn>(fn));
}

// Writes one sample of an occasional topic (weights, status) and sends it at once: the
// loopback configuration batches writes (WriteBatch), and an unflushed write can wait
// indefinitely for the next one. Streams (transitions) flush once per burst instead.
Status WriteNow(const Endpoint& writer, const void* sample, const char* what);

// The writer of `topic` (type `desc`) in run `run`, with `qos` (taken over).
Result<Endpoint> OpenWriter(const Domain& domain, const std::string& run,
                            const dds_topic_descriptor_t* desc, const char* topic, dds_qos_t* qos);
// The reader of `topic` in run `run`, with `qos` (taken over) and an optional listener.
Result<Endpoint> OpenReader(const Domain& domain, const std::string& run,
                            const dds_topic_descriptor_t* desc, const char* topic, dds_qos_t* qos,
                            const dds_listener_t* listener = nullptr);
// The same over several partitions (names or patterns), e.g. a run's and its shards'.
Result<Endpoint> OpenReader(const Domain& domain, const std::vector<std::string>& partitions,
                            const dds_topic_descriptor_t* desc, const char* topic, dds_qos_t* qos,
                            const dds_listener_t* listener = nullptr);

}  // namespace flotilla::dds
