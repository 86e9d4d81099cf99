#include "common/dds/weights_publisher.h"

#include <vector>

namespace flotilla::dds {

Result<std::unique_ptr<WeightsPublisher>> WeightsPublisher::Create(const Domain& domain,
                                                                   const std::string& run,
                                                                   uint64_t incarnation) {
  std::unique_ptr<WeightsPublisher> w(new WeightsPublisher());
  w->run_ = run;
  w->incarnation_ = incarnation;
  auto writer =
      OpenWriter(domain, run, &flotilla_msg_PolicyWeights_desc, kWeightsTopic, WeightsQos());
  if (!writer.ok()) return writer.status();
  w->writer_ = std::move(writer).value();
  return w;
}

Status WeightsPublisher::Publish(const PolicyParams& params, uint64_t version) {
  std::vector<flotilla_msg_AgentPolicy> agents;
  std::vector<std::vector<flotilla_msg_Layer>> layers;
  flotilla_msg_PolicyWeights msg;
  FillPolicyMessage(params, run_, version, &agents, &layers, &msg);
  msg.incarnation = incarnation_;
  return WriteNow(writer_, &msg, "dds_write(PolicyWeights)");
}

}  // namespace flotilla::dds
