#include "learner/learner_group.h"

#include <torch/torch.h>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <algorithm>
#include <exception>
#include <sstream>
#include <utility>
#include <vector>

namespace flotilla::learner {
namespace {

// torch's messages run to a stack trace; the first line says what happened.
std::string FirstLine(const std::exception& e) {
  const auto* c10 = dynamic_cast<const c10::Error*>(&e);
  std::string what = c10 != nullptr ? c10->what_without_backtrace() : e.what();
  const size_t end = what.find('\n');
  return end == std::string::npos ? what : what.substr(0, end);
}

std::string Seconds(std::chrono::milliseconds t) {
  std::ostringstream s;
  s << static_cast<double>(t.count()) / 1000.0 << " s";
  return s.str();
}

}  // namespace

struct LearnerGroup::Impl {
  GroupSettings settings;
  c10::intrusive_ptr<c10d::TCPStore> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> group;
  Status failed;  // the first failure; later calls return it without talking to the others

  Status Fail(Status s) {
    failed = s;
    return s;
  }

  std::string Who() const {
    return "learner group: rank " + std::to_string(settings.rank) + " of " +
           std::to_string(settings.world_size);
  }
};

Result<std::unique_ptr<LearnerGroup>> LearnerGroup::Join(
    const GroupSettings& settings, const std::function<void(uint16_t)>& listening) {
  if (settings.world_size < 1 || settings.rank < 0 || settings.rank >= settings.world_size) {
    return Status::BadInput("learner group: rank " + std::to_string(settings.rank) +
                            " is not in a group of " + std::to_string(settings.world_size) +
                            " (ranks are 0 to world size - 1)");
  }
  if (settings.rank != 0 && settings.store_port == 0) {
    return Status::BadInput("learner group: rank " + std::to_string(settings.rank) +
                            " needs the store's port (rank 0's); 0 means any port on rank 0 only");
  }
  auto impl = std::make_unique<Impl>();
  impl->settings = settings;
  const std::string store = settings.store_host + ":" + std::to_string(settings.store_port);
  try {
    c10d::TCPStoreOptions opts;
    opts.port = settings.store_port;
    opts.isServer = settings.rank == 0;
    opts.numWorkers = static_cast<size_t>(settings.world_size);
    // Rank 0 hands out its port before the others can have joined.
    opts.waitWorkers = false;
    // The store's own client gives up at once under about a second (its retry loop counts
    // whole seconds); joining and the collectives keep settings.timeout.
    opts.timeout = std::max(settings.timeout, std::chrono::milliseconds(2000));
    impl->store = c10::make_intrusive<c10d::TCPStore>(settings.store_host, opts);
  } catch (const std::exception& e) {
    return Status::Transport(impl->Who() + ": cannot " + (settings.rank == 0 ? "start" : "reach") +
                             " the store at " + store + ": " + FirstLine(e));
  }
  impl->settings.store_port = impl->store->getPort();
  if (settings.rank == 0 && listening) listening(impl->settings.store_port);
  try {
    auto options = c10d::ProcessGroupGloo::Options::create(settings.timeout);
    options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname(settings.bind_host));
    // One thread for the collectives: the trainer waits on each, and the cores are its.
    options->threads = 1;
    impl->group = c10::make_intrusive<c10d::ProcessGroupGloo>(impl->store, settings.rank,
                                                              settings.world_size, options);
  } catch (const std::exception& e) {
    return Status::Transport(impl->Who() + ": the others did not all join through the store at " +
                             settings.store_host + ":" + std::to_string(impl->settings.store_port) +
                             " within " + Seconds(settings.timeout) + ": " + FirstLine(e));
  }
  return std::unique_ptr<LearnerGroup>(new LearnerGroup(std::move(impl)));
}

LearnerGroup::LearnerGroup(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
LearnerGroup::~LearnerGroup() = default;

int LearnerGroup::rank() const { return impl_->settings.rank; }
int LearnerGroup::world_size() const { return impl_->settings.world_size; }
uint16_t LearnerGroup::store_port() const { return impl_->settings.store_port; }

Status LearnerGroup::status() const { return impl_->failed; }

Status LearnerGroup::AllReduceSum(float* data, size_t n) {
  if (!impl_->failed.ok()) return impl_->failed;
  if (impl_->settings.world_size == 1 || n == 0) return Status::Ok();
  try {
    std::vector<at::Tensor> tensors{
        torch::from_blob(data, {static_cast<int64_t>(n)}, torch::kFloat32)};
    impl_->group->allreduce(tensors)->wait(impl_->settings.timeout);
  } catch (const std::exception& e) {
    return impl_->Fail(Status::Transport(impl_->Who() +
                                         ": a gradient all-reduce failed (a rank stopped, "
                                         "or did not answer within " +
                                         Seconds(impl_->settings.timeout) + "): " + FirstLine(e)));
  }
  return Status::Ok();
}

Result<std::vector<int64_t>> LearnerGroup::AllGather(int64_t value) {
  if (!impl_->failed.ok()) return impl_->failed;
  const int world = impl_->settings.world_size;
  if (world == 1) return std::vector<int64_t>{value};
  std::vector<std::vector<at::Tensor>> all(1);
  try {
    std::vector<at::Tensor> mine{torch::full({1}, value, torch::dtype(torch::kInt64))};
    for (int r = 0; r < world; ++r) all[0].push_back(torch::zeros({1}, torch::kInt64));
    impl_->group->allgather(all, mine)->wait(impl_->settings.timeout);
  } catch (const std::exception& e) {
    return impl_->Fail(Status::Transport(impl_->Who() +
                                         ": an all-gather failed (a rank stopped, or did not "
                                         "answer within " +
                                         Seconds(impl_->settings.timeout) + "): " + FirstLine(e)));
  }
  std::vector<int64_t> values;
  for (const at::Tensor& t : all[0]) values.push_back(t.item<int64_t>());
  return values;
}

Status LearnerGroup::Broadcast(std::string* bytes) {
  if (!impl_->failed.ok()) return impl_->failed;
  if (impl_->settings.world_size == 1) return Status::Ok();
  try {
    std::vector<at::Tensor> size{
        torch::full({1}, static_cast<int64_t>(bytes->size()), torch::dtype(torch::kInt64))};
    impl_->group->broadcast(size)->wait(impl_->settings.timeout);
    const int64_t n = size[0].item<int64_t>();
    if (impl_->settings.rank != 0) bytes->assign(static_cast<size_t>(n), '\0');
    if (n > 0) {
      std::vector<at::Tensor> data{torch::from_blob(bytes->data(), {n}, torch::kUInt8)};
      impl_->group->broadcast(data)->wait(impl_->settings.timeout);
    }
  } catch (const std::exception& e) {
    return impl_->Fail(Status::Transport(impl_->Who() +
                                         ": a broadcast from rank 0 failed (a rank stopped, or "
                                         "did not answer within " +
                                         Seconds(impl_->settings.timeout) + "): " + FirstLine(e)));
  }
  return Status::Ok();
}

Status LearnerGroup::CheckAgreement(uint64_t digest, int64_t updates) {
  Result<std::vector<int64_t>> all = AllGather(static_cast<int64_t>(digest));
  if (!all.ok()) {
    return Status::Transport(all.status().message() + " (in the parameter check)");
  }
  const std::vector<int64_t>& digests = all.value();
  for (size_t r = 1; r < digests.size(); ++r) {
    if (digests[r] != digests[0]) {
      return impl_->Fail(Status::Error(
          impl_->Who() + ": after " + std::to_string(updates) + " updates rank " +
          std::to_string(r) +
          "'s networks differ from rank 0's: the ranks diverged, so the run stops (restart it "
          "from the last checkpoint)"));
    }
  }
  return Status::Ok();
}

}  // namespace flotilla::learner
