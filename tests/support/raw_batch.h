#pragma once

#include <cstring>
#include <string>
#include <vector>

#include "common/dds/sequence.h"
#include "common/dds/transition_codec.h"
#include "common/env_spec.h"
#include "idl/messages.h"

namespace flotilla::testing {

// Owns the arrays of one raw TransitionBatch sample of actor 9, constant values, a valid
// checksum; tests edit fields or arrays (then Point() and, for a valid batch, Seal()).
struct RawBatch {
  std::string run;
  std::vector<float> obs, actions, rewards, next_obs;
  std::vector<uint8_t> terminal, truncated;
  flotilla_msg_TransitionBatch msg;

  RawBatch(const std::string& r, const EnvSpec& s, uint32_t count, uint64_t seq) : run(r) {
    const size_t k = s.num_agents;
    obs.assign(count * k * s.obs_dim, 0.25f);
    next_obs.assign(count * k * s.obs_dim, -0.5f);
    actions.assign(count * k * s.action_dim, 0.1f);
    rewards.assign(count * k, 1.0f);
    terminal.assign(count * k, 0);
    truncated.assign(count * k, 0);
    std::memset(&msg, 0, sizeof(msg));
    msg.actor_id = 9;
    msg.sequence_number = seq;
    msg.num_agents = s.num_agents;
    msg.obs_dim = s.obs_dim;
    msg.action_dim = s.action_dim;
    msg.count = count;
    Point();
    Seal();
  }
  // Re-points the message at the arrays (after a test edits them).
  void Point() {
    msg.run = const_cast<char*>(run.c_str());
    dds::BorrowSequence(obs, &msg.obs);
    dds::BorrowSequence(actions, &msg.actions);
    dds::BorrowSequence(rewards, &msg.rewards);
    dds::BorrowSequence(next_obs, &msg.next_obs);
    dds::BorrowSequence(terminal, &msg.terminal);
    dds::BorrowSequence(truncated, &msg.truncated);
  }
  void Seal() { msg.checksum = dds::PayloadChecksum(msg); }
};

}  // namespace flotilla::testing
