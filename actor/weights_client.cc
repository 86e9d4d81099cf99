#include "actor/weights_client.h"

#include <iostream>

#include "common/dds_topics.h"

namespace flotilla::actor {

WeightsClient::WeightsClient(std::string run, PolicyShape shape, int max_envs)
    : run_(std::move(run)), shape_(std::move(shape)), max_envs_(max_envs) {}

Result<std::unique_ptr<WeightsClient>> WeightsClient::Start(const dds::Domain& domain,
                                                            const std::string& run,
                                                            const PolicyShape& shape,
                                                            int max_envs) {
  std::unique_ptr<WeightsClient> c(new WeightsClient(run, shape, max_envs));
  auto reader = dds::OpenReader(domain, run, &flotilla_msg_PolicyWeights_desc, dds::kWeightsTopic,
                                dds::WeightsQos());
  if (!reader.ok()) return reader.status();
  c->reader_ = std::move(reader).value();
  dds_set_status_mask(c->reader_.endpoint.get(), DDS_DATA_AVAILABLE_STATUS);
  auto ws = dds::Make(dds_create_waitset(domain.participant()), "dds_create_waitset");
  if (!ws.ok()) return ws.status();
  c->waitset_ = std::move(ws).value();
  auto guard =
      dds::Make(dds_create_guardcondition(domain.participant()), "dds_create_guardcondition");
  if (!guard.ok()) return guard.status();
  c->stop_guard_ = std::move(guard).value();
  for (dds_entity_t e : {c->reader_.endpoint.get(), c->stop_guard_.get()}) {
    if (Status s = dds::Check(dds_waitset_attach(c->waitset_.get(), e, e), "dds_waitset_attach");
        !s.ok()) {
      return s;
    }
  }
  c->thread_ = std::thread([p = c.get()] { p->Loop(); });
  return c;
}

WeightsClient::~WeightsClient() {
  stop_ = true;
  dds_set_guardcondition(stop_guard_.get(), true);
  if (thread_.joinable()) thread_.join();
}

void WeightsClient::Loop() {
  while (!stop_) {
    dds_waitset_wait(waitset_.get(), nullptr, 0, DDS_MSECS(500));
    if (!stop_) TakeAll();
  }
}

void WeightsClient::TakeAll() {
  dds::TakeEach<flotilla_msg_PolicyWeights>(reader_, [this](const flotilla_msg_PolicyWeights& w) {
    const Status s = ValidatePolicy(w, run_, shape_);
    if (!s.ok()) {
      ++rejected_;
      std::cerr << "flotilla-actor: rejected weights version " << w.version << ": " << s.message()
                << "; keeping the current policy\n";
      return;
    }
    auto runtime = std::make_shared<PolicyRuntime>(ParamsFromMessage(w), w.version, max_envs_);
    std::lock_guard<std::mutex> lock(mu_);
    if (w.version >= newest_version_) {
      newest_version_ = w.version;
      pending_ = std::move(runtime);
      pending_cv_.notify_all();
    }
  });
}

std::shared_ptr<PolicyRuntime> WeightsClient::TakeNewer() {
  std::lock_guard<std::mutex> lock(mu_);
  return std::move(pending_);
}

bool WeightsClient::WaitForPending(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mu_);
  return pending_cv_.wait_for(lock, timeout, [&] { return pending_ != nullptr; });
}

}  // namespace flotilla::actor
