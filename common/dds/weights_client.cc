#include "common/dds/weights_client.h"

#include "common/log.h"

namespace flotilla::dds {

Status WeightsInbox::Offer(const flotilla_msg_PolicyWeights& w) {
  if (Status s = ValidatePolicy(w, run_, shape_); !s.ok()) {
    ++rejected_;
    return s;
  }
  auto received = std::make_shared<ReceivedPolicy>();
  received->version = w.version;
  received->incarnation = w.incarnation;
  received->params = ParamsFromMessage(w);
  std::lock_guard<std::mutex> lock(mu_);
  if (!any_ || w.incarnation != incarnation_ || w.version >= newest_version_) {
    if (any_ && w.incarnation != incarnation_) {
      log::Info("weights from a new learner (incarnation {:x}) at version {}", w.incarnation,
                w.version);
    }
    any_ = true;
    newest_version_ = w.version;
    incarnation_ = w.incarnation;
    pending_ = std::move(received);
    pending_cv_.notify_all();
  }
  return Status::Ok();
}

std::shared_ptr<const ReceivedPolicy> WeightsInbox::Take() {
  std::lock_guard<std::mutex> lock(mu_);
  return std::move(pending_);
}

bool WeightsInbox::WaitForPending(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mu_);
  return pending_cv_.wait_for(lock, timeout, [&] { return pending_ != nullptr; });
}

Result<std::unique_ptr<WeightsClient>> WeightsClient::Start(const Domain& domain,
                                                            const std::string& run,
                                                            const PolicyShape& shape) {
  std::unique_ptr<WeightsClient> c(new WeightsClient(run, shape));
  auto reader =
      OpenReader(domain, run, &flotilla_msg_PolicyWeights_desc, kWeightsTopic, WeightsQos());
  if (!reader.ok()) return reader.status();
  c->reader_ = std::move(reader).value();
  dds_set_status_mask(c->reader_.endpoint.get(), DDS_DATA_AVAILABLE_STATUS);
  auto ws = Make(dds_create_waitset(domain.participant()), "dds_create_waitset");
  if (!ws.ok()) return ws.status();
  c->waitset_ = std::move(ws).value();
  auto guard = Make(dds_create_guardcondition(domain.participant()), "dds_create_guardcondition");
  if (!guard.ok()) return guard.status();
  c->stop_guard_ = std::move(guard).value();
  for (dds_entity_t e : {c->reader_.endpoint.get(), c->stop_guard_.get()}) {
    if (Status s = Check(dds_waitset_attach(c->waitset_.get(), e, e), "dds_waitset_attach");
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
    if (stop_) break;
    TakeEach<flotilla_msg_PolicyWeights>(reader_, [this](const flotilla_msg_PolicyWeights& w) {
      if (Status s = inbox_.Offer(w); !s.ok()) {
        log::Warn("rejected weights version {}: {}; keeping the current policy", w.version,
                  s.message());
      }
    });
  }
}

}  // namespace flotilla::dds
