#include "policy/policy_file.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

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
    uint32_t in_dim = params.obs_dim;
    for (const proto::DenseLayerProto& l : a.layers()) {
      if (l.cols() != in_dim ||
          static_cast<uint64_t>(l.weight_size()) != uint64_t{l.rows()} * l.cols() ||
          static_cast<uint32_t>(l.bias_size()) != l.rows()) {
        return Status::BadInput(path + ": inconsistent layer shapes (corrupt file?)");
      }
      DenseLayer d;
      d.rows = l.rows();
      d.cols = l.cols();
      d.weight.assign(l.weight().begin(), l.weight().end());
      d.bias.assign(l.bias().begin(), l.bias().end());
      for (const std::vector<float>* values : {&d.weight, &d.bias}) {
        for (float v : *values) {
          if (!std::isfinite(v)) return Status::BadInput(path + ": non-finite weight or bias");
        }
      }
      in_dim = d.rows;
      layers.push_back(std::move(d));
    }
    if (layers.empty() || in_dim != params.action_dim) {
      return Status::BadInput(path + ": an agent's last layer does not produce the actions");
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
