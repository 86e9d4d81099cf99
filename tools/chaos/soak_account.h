#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"

namespace flotilla::tools {

// One actor life (actor id + incarnation) as its own last status line and the learner's
// final checkpoint tell it.
struct LifeAccount {
  uint32_t actor_id = 0;
  uint64_t incarnation = 0;
  bool clean_exit = false;  // its last status was the final one (SIGTERM), not a kill
  // From its last status line (the final one, or at most a status period before a kill).
  uint64_t sent = 0, acked = 0, queued = 0, resent = 0, dropped = 0, released = 0;
  // The learner's final ledger: transitions it holds of this life, and batches missing
  // inside the numbers it received (written but never arrived, or not written again).
  uint64_t in_learner = 0;
  uint64_t gaps = 0;
  bool in_ledger = false;

  // Held by the actor without the learner's acknowledgement when it ended (at its last
  // status): the most a kill can lose.
  uint64_t unacked() const { return sent - acked + queued; }
};

// The soak's books: every life, and what breaks the promise "every acknowledged transition
// is in the learner's replay table, and nothing else is missing but what a killed actor held
// unacknowledged".
struct SoakAccount {
  std::vector<LifeAccount> lives;
  uint64_t acked = 0, in_learner = 0, unacked_at_kills = 0, unacked_at_end = 0;
  int killed_lives = 0;
  int learner_lives = 0;  // summed over a group's ranks
  // Summed over the learner's lives (RUN_DIR/metrics.csv): batches rejected by validation
  // (none may enter the replay table) and batches written again that it held already.
  uint64_t rejected = 0, duplicates = 0;
  std::vector<std::string> problems;  // empty: the books balance
};

// Reads RUN_DIR/actor-*.log (the actors' --json status lines, as `flotilla train` keeps them),
// RUN_DIR/checkpoint/manifest.textproto (the final ledger) and RUN_DIR/metrics.csv, and the
// same two files of every RUN_DIR/rank-r of a learner group (each rank's shard). Errors:
// missing or unreadable files, named.
Result<SoakAccount> AccountSoak(const std::string& run_dir);

}  // namespace flotilla::tools
