#include "policy/policy_file.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "common/policy_structure.h"
#include "idl/policy.pb.h"
#include "policy/policy_runtime.h"

namespace flotilla::policy {

Status SavePolicy(const std::string& path, const PolicyParams& params, const PolicyMeta& meta) {
  proto::ExportedPolicy p;
  p.set_version(meta.version);
  p.set_obs_dim(params.obs_dim);
  p.set_action_dim(params.action_dim);
  p.set_hidden_activation(params.hidden_activation);
  p.set_output_activation(params.output_activation);
  p.set_scenario_name(meta.scenario_name);
  p.set_observation(meta.observation);
  p.set_num_usvs(meta.num_usvs);
  if (meta.eval_success_rate >= 0) {
    p.set_eval_success_rate(meta.eval_success_rate);
    p.set_eval_usv_collision_rate(meta.eval_usv_collision_rate);
  }
  for (const auto& layers : params.agents) {
    proto::AgentPolicyProto* a = p.add_agents();
    for (const DenseLayer& d : layers) {
      proto::DenseLayerProto* l = a->add_layers();
      l->set_rows(d.rows);
      l->set_cols(d.cols);
      if (d.kind != DenseLayer::kDense) {
        l->set_kind(static_cast<proto::DenseLayerProto::Kind>(d.kind));
        l->set_offset(d.offset);
        l->set_count(d.count);
      }
      *l->mutable_weight() = {d.weight.begin(), d.weight.end()};
      *l->mutable_bias() = {d.bias.begin(), d.bias.end()};
    }
  }
  std::string bytes;
  if (!p.SerializeToString(&bytes)) return Status::Error(path + ": cannot serialise the policy");
  return WriteFileAtomically(path, bytes);
}

Result<PolicyParams> LoadPolicy(const std::string& path, PolicyMeta* meta) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::BadInput(path + ": cannot open policy file (does it exist?)");
  std::stringstream buf;
  buf << in.rdbuf();
  proto::ExportedPolicy p;
  if (!p.ParseFromString(buf.str())) {
    return Status::BadInput(path + ": not a policy file (corrupt or truncated)");
  }
  PolicyParams params;
  params.obs_dim = p.obs_dim();
  params.action_dim = p.action_dim();
  params.hidden_activation = p.hidden_activation();
  params.output_activation = p.output_activation();
  if (p.agents_size() == 0 || params.obs_dim == 0 || params.action_dim == 0) {
    return Status::BadInput(path + ": policy file has no agents or no sizes");
  }
  for (const std::string* a : {&params.hidden_activation, &params.output_activation}) {
    if (!PolicyRuntime::KnownActivation(*a)) {
      return Status::BadInput(path + ": activation '" + *a +
                              "' is none of relu, tanh, linear (corrupt file?)");
    }
  }
  for (const proto::AgentPolicyProto& a : p.agents()) {
    std::vector<DenseLayer> layers;
    for (const proto::DenseLayerProto& l : a.layers()) {
      DenseLayer d;
      d.rows = l.rows();
      d.cols = l.cols();
      d.kind = static_cast<uint32_t>(l.kind());
      d.offset = l.offset();
      d.count = l.count();
      d.weight.assign(l.weight().begin(), l.weight().end());
      d.bias.assign(l.bias().begin(), l.bias().end());
      layers.push_back(std::move(d));
    }
    const std::string problem = LayerProblem(layers, params.obs_dim, params.action_dim);
    if (!problem.empty()) {
      return Status::BadInput(path + ": agent " + std::to_string(params.agents.size()) + " " +
                              problem + " (corrupt file?)");
    }
    params.agents.push_back(std::move(layers));
  }
  if (meta != nullptr) {
    meta->version = p.version();
    meta->scenario_name = p.scenario_name();
    meta->observation = p.observation();
    meta->num_usvs = p.num_usvs();
    meta->eval_success_rate = p.has_eval_success_rate() ? p.eval_success_rate() : -1;
    meta->eval_usv_collision_rate =
        p.has_eval_usv_collision_rate() ? p.eval_usv_collision_rate() : -1;
  }
  return params;
}

}  // namespace flotilla::policy
