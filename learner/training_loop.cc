#include "learner/training_loop.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

#include "common/checksum.h"
#include "common/log.h"

namespace flotilla::learner {
namespace {

// A digest of the update count and every actor weight, bit for bit.
uint64_t ActorDigest(const PolicyParams& p, int64_t updates) {
  Checksum c;
  c.Add(&updates, sizeof(updates));
  for (const auto& agent : p.agents) {
    for (const DenseLayer& l : agent) {
      c.Add(l.weight.data(), l.weight.size() * sizeof(float));
      c.Add(l.bias.data(), l.bias.size() * sizeof(float));
    }
  }
  return c.value();
}

}  // namespace

TrainingLoop::TrainingLoop(Parts parts, int publish_every, uint64_t version)
    : parts_(std::move(parts)), publish_every_(publish_every), version_(version) {}

Result<bool> TrainingLoop::Step(std::chrono::milliseconds timeout) {
  if (stopped()) return false;
  GradientReducer* group = parts_.group;
  bool ready = parts_.limiter->AwaitSample(timeout);
  if (agreed_next_) {
    // This rank promised the others this update (a stop asked since travels with it).
    agreed_next_ = false;
    if (!ready) {
      return Status::Error(
          "learner group: the rate limiter refused an update this rank had agreed to");
    }
  } else if (group != nullptr) {
    Result<bool> all = VoteNow(ready);
    if (!all.ok()) return all.status();
    ready = all.value();
  }
  if (!ready) return false;
  if (group != nullptr && !checked_start_) {
    if (Status s = AlignWithRankZero(); !s.ok()) return s;
    // Ranks that started from different networks stop before the first update.
    if (Status s =
            group->CheckAgreement(ActorDigest(parts_.trainer->Policy(), updates()), updates());
        !s.ok()) {
      return s;
    }
    checked_start_ = true;
  }
  if (VoteCarrier* votes = parts_.votes; votes != nullptr) {
    const int64_t after = updates() + 1;
    votes->Arm([this, after] {
      return Ballot(parts_.limiter->CanSampleAfter(1),
                    stop_requested_ || (parts_.stop_at > 0 && after >= parts_.stop_at));
    });
  }
  stats_ = parts_.trainer->Update(*parts_.replay, version_);
  if (group != nullptr) {
    TakeCarriedVotes();
    if (!group->status().ok()) return group->status();
    if (updates() % parts_.check_every == 0) {
      if (Status s =
              group->CheckAgreement(ActorDigest(parts_.trainer->Policy(), updates()), updates());
          !s.ok()) {
        return s;
      }
    }
  }
  parts_.limiter->Sampled();
  if (updates() % publish_every_ == 0) {
    if (Status s = PublishNow(); !s.ok()) return s;
  }
  return true;
}

VoteCarrier::Votes TrainingLoop::Ballot(bool ready, bool stop) {
  return {ready ? 0.0f : 1.0f, stop ? 1.0f : 0.0f};
}

bool TrainingLoop::Tally(const VoteCarrier::Votes& sums) {
  if (sums[1] > 0) {
    group_stopped_ = true;
    return false;
  }
  return sums[0] == 0;
}

Result<bool> TrainingLoop::VoteNow(bool ready) {
  // The update's all-reduces need every rank, so all update or none.
  VoteCarrier::Votes votes = Ballot(ready, stop_requested_);
  if (Status s = parts_.group->AllReduceSum(votes.data(), votes.size()); !s.ok()) return s;
  return Tally(votes);
}

void TrainingLoop::TakeCarriedVotes() {
  VoteCarrier* votes = parts_.votes;
  if (votes == nullptr) return;
  votes->Disarm();
  // A trainer that made no all-reduce carried no votes: the next Step votes on its own.
  // A stop takes effect after this update, which every rank has made.
  if (const std::optional<VoteCarrier::Votes>& sums = votes->carried(); sums.has_value()) {
    agreed_next_ = Tally(*sums);
  }
}

Status TrainingLoop::AlignWithRankZero() {
  GradientReducer* group = parts_.group;
  Result<std::vector<int64_t>> all = group->AllGather(updates());
  if (!all.ok()) return all.status();
  const std::vector<int64_t>& at = all.value();
  if (std::all_of(at.begin(), at.end(), [&](int64_t u) { return u == at[0]; })) {
    return Status::Ok();
  }
  const int rank = group->rank();
  const std::string& file = parts_.align_file;
  std::string state;  // stays empty on rank 0 if it cannot save: the others then stop too
  Status saved = Status::Ok();
  if (rank == 0) {
    FileDigest digest;
    saved = parts_.trainer->Save(file, &digest);
    if (saved.ok()) {
      std::ifstream in(file, std::ios::binary);
      state.assign(std::istreambuf_iterator<char>(in), {});
    }
  }
  if (Status s = group->Broadcast(&state); !s.ok()) return s;
  if (!saved.ok()) return saved.Prefixed("learner group: sharing rank 0's networks: ");
  if (state.empty()) {
    return Status::Error("learner group: rank 0 could not share its networks (see its log)");
  }
  if (rank != 0 && at[static_cast<size_t>(rank)] != at[0]) {
    {
      std::ofstream out(file, std::ios::binary | std::ios::trunc);
      out.write(state.data(), static_cast<std::streamsize>(state.size()));
      if (!out) return Status::Io(file + ": cannot write rank 0's networks");
    }
    if (Status s = parts_.trainer->Load(file, /*weights_only=*/false); !s.ok()) {
      return s.Prefixed("learner group: loading rank 0's networks: ");
    }
    log::Warn(
        "learner group: rank {} resumed at update {}, rank 0 at {}: this rank continues from "
        "rank 0's networks and optimiser state, with its own replay shard and journal",
        rank, at[static_cast<size_t>(rank)], at[0]);
  }
  std::remove(file.c_str());
  return Status::Ok();
}

Status TrainingLoop::PublishNow() {
  version_ = static_cast<uint64_t>(updates());
  return parts_.publish(parts_.trainer->Policy(), version_);
}

}  // namespace flotilla::learner
