#include "tools/process/actor_metrics.h"

namespace flotilla::tools {

void ExportActorStatus(const flotilla_msg_ActorStatus& s, MetricsExporter* m) {
  const std::map<std::string, std::string> l = {{"run", s.run == nullptr ? "" : s.run},
                                                {"actor_id", std::to_string(s.actor_id)}};
  m->Total("flotilla_actor_env_steps_total", "env steps this actor ran", l, double(s.env_steps));
  m->Total("flotilla_actor_episodes_total", "episodes this actor finished", l, double(s.episodes));
  m->Total("flotilla_actor_transitions_sent_total", "transitions written to the learner", l,
           double(s.transitions_sent));
  m->Total("flotilla_actor_transitions_acked_total",
           "transitions the learner acknowledged (journaled)", l, double(s.transitions_acked));
  m->Total("flotilla_actor_transitions_resent_total",
           "transitions written again to a restarted or reconnected learner", l,
           double(s.transitions_resent));
  m->Total("flotilla_actor_transitions_dropped_total", "transitions dropped over the memory cap", l,
           double(s.transitions_dropped));
  m->Total("flotilla_actor_write_timeouts_total", "writes that blocked past write_timeout_ms", l,
           double(s.write_timeouts));
  m->Total("flotilla_actor_weights_rejected_total", "policy weights samples rejected", l,
           double(s.weights_rejected));
  m->Level("flotilla_actor_transitions_queued", "transitions waiting for a learner", l,
           double(s.transitions_queued));
  m->Level("flotilla_actor_env_steps_per_second", "env steps per second over the last 10 s", l,
           s.env_steps_per_s);
  m->Level("flotilla_actor_env_steps_per_second_average", "env steps per second since the start", l,
           s.env_steps_per_s_avg);
  m->Level("flotilla_actor_throttled_share",
           "share of the last 10 s held back by the learner (paused or paced)", l,
           s.throttled_share);
  m->Level("flotilla_actor_policy_version", "policy version in use (learner updates)", l,
           double(s.policy_version));
  m->Level("flotilla_actor_throttled", "1 while the learner asks actors to slow down", l,
           s.throttled ? 1 : 0);
  m->Level("flotilla_actor_learner_pace", "env steps per second the learner asks for (0: at will)",
           l, s.learner_pace);
}

}  // namespace flotilla::tools
