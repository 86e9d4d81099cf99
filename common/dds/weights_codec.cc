#include "common/dds/weights_codec.h"

#include <cmath>
#include <cstring>

#include "common/checksum.h"
#include "common/dds/sequence.h"
#include "common/policy_structure.h"

namespace flotilla::dds {
namespace {

bool KnownActivation(const char* a, bool output) {
  if (a == nullptr) return false;
  const std::string s = a;
  return s == "relu" || s == "tanh" || (output && s == "linear");
}

bool Finite(const dds_sequence_float& s) {
  for (uint32_t i = 0; i < s._length; ++i) {
    if (!std::isfinite(s._buffer[i])) return false;
  }
  return true;
}

}  // namespace

uint64_t PolicyChecksum(const flotilla_msg_PolicyWeights& w) {
  Checksum c;
  c.Add(&w.version, sizeof(w.version));
  c.Add(&w.obs_dim, sizeof(w.obs_dim));
  c.Add(&w.action_dim, sizeof(w.action_dim));
  for (uint32_t a = 0; a < w.agents._length; ++a) {
    const flotilla_msg_AgentPolicy& ap = w.agents._buffer[a];
    for (const char* s : {ap.hidden_activation, ap.output_activation}) {
      if (s != nullptr) c.Add(s, std::strlen(s));
    }
    for (uint32_t l = 0; l < ap.layers._length; ++l) {
      const flotilla_msg_Layer& layer = ap.layers._buffer[l];
      c.Add(&layer.rows, sizeof(layer.rows));
      c.Add(&layer.cols, sizeof(layer.cols));
      if (layer.kind != DenseLayer::kDense) {
        for (const uint32_t* v : {&layer.kind, &layer.offset, &layer.count}) c.Add(v, sizeof(*v));
      }
      c.Add(layer.weight._buffer, sizeof(float) * layer.weight._length);
      c.Add(layer.bias._buffer, sizeof(float) * layer.bias._length);
    }
  }
  return c.value();
}

void FillPolicyMessage(const PolicyParams& params, const std::string& run, uint64_t version,
                       std::vector<flotilla_msg_AgentPolicy>* agents,
                       std::vector<std::vector<flotilla_msg_Layer>>* layers,
                       flotilla_msg_PolicyWeights* msg) {
  std::memset(msg, 0, sizeof(*msg));
  msg->run = const_cast<char*>(run.c_str());
  msg->version = version;
  msg->obs_dim = params.obs_dim;
  msg->action_dim = params.action_dim;
  agents->assign(params.agents.size(), flotilla_msg_AgentPolicy{});
  layers->assign(params.agents.size(), {});
  for (size_t a = 0; a < params.agents.size(); ++a) {
    std::vector<flotilla_msg_Layer>& ls = (*layers)[a];
    ls.assign(params.agents[a].size(), flotilla_msg_Layer{});
    for (size_t l = 0; l < ls.size(); ++l) {
      const DenseLayer& src = params.agents[a][l];
      ls[l].rows = src.rows;
      ls[l].cols = src.cols;
      ls[l].kind = src.kind;
      ls[l].offset = src.offset;
      ls[l].count = src.count;
      BorrowSequence(src.weight, &ls[l].weight);
      BorrowSequence(src.bias, &ls[l].bias);
    }
    flotilla_msg_AgentPolicy& ap = (*agents)[a];
    ap.hidden_activation = const_cast<char*>(params.hidden_activation.c_str());
    ap.output_activation = const_cast<char*>(params.output_activation.c_str());
    BorrowSequence(ls, &ap.layers);
  }
  BorrowSequence(*agents, &msg->agents);
  msg->checksum = PolicyChecksum(*msg);
}

Status ValidatePolicy(const flotilla_msg_PolicyWeights& w, const std::string& run,
                      const PolicyShape& shape) {
  const uint32_t num_agents = shape.networks();
  const uint32_t obs_dim = static_cast<uint32_t>(shape.env.obs_dim);
  const uint32_t action_dim = static_cast<uint32_t>(shape.env.action_dim);
  if (w.run == nullptr || run != w.run) {
    return Status::BadInput("weights for run '" + std::string(w.run ? w.run : "") +
                            "', expected '" + run + "'");
  }
  if (w.obs_dim != obs_dim || w.action_dim != action_dim || w.agents._length != num_agents) {
    return Status::BadInput("weights shape (agents " + std::to_string(w.agents._length) + ", obs " +
                            std::to_string(w.obs_dim) + ", actions " +
                            std::to_string(w.action_dim) + ") does not match the run (agents " +
                            std::to_string(num_agents) + ", obs " + std::to_string(obs_dim) +
                            ", actions " + std::to_string(action_dim) + ")");
  }
  const std::vector<DenseLayer> expected = LayerShapes(shape);
  for (uint32_t a = 0; a < w.agents._length; ++a) {
    const flotilla_msg_AgentPolicy& ap = w.agents._buffer[a];
    const std::string who = "agent " + std::to_string(a);
    if (!KnownActivation(ap.hidden_activation, false) ||
        !KnownActivation(ap.output_activation, true)) {
      return Status::BadInput(who + ": unknown activation");
    }
    if (ap.layers._length != expected.size()) {
      return Status::BadInput(who + ": " + std::to_string(ap.layers._length) +
                              " layers, expected " + std::to_string(expected.size()));
    }
    for (uint32_t l = 0; l < ap.layers._length; ++l) {
      const flotilla_msg_Layer& layer = ap.layers._buffer[l];
      const DenseLayer& want = expected[l];
      const std::string where = who + " layer " + std::to_string(l);
      if (layer.kind != want.kind || layer.offset != want.offset || layer.count != want.count) {
        return Status::BadInput(where + ": kind " + std::to_string(layer.kind) + " at " +
                                std::to_string(layer.offset) + " x" + std::to_string(layer.count) +
                                ", expected kind " + std::to_string(want.kind) + " at " +
                                std::to_string(want.offset) + " x" + std::to_string(want.count));
      }
      if (layer.rows != want.rows || layer.cols != want.cols ||
          layer.weight._length != static_cast<uint64_t>(want.rows) * want.cols ||
          layer.bias._length != want.rows) {
        return Status::BadInput(where + ": shape " + std::to_string(layer.rows) + "x" +
                                std::to_string(layer.cols) + " with " +
                                std::to_string(layer.weight._length) + " weights, expected " +
                                std::to_string(want.rows) + "x" + std::to_string(want.cols));
      }
      if (!Finite(layer.weight) || !Finite(layer.bias)) {
        return Status::BadInput(where + ": non-finite parameter");
      }
    }
  }
  if (PolicyChecksum(w) != w.checksum) return Status::BadInput("bad checksum");
  return Status::Ok();
}

PolicyParams ParamsFromMessage(const flotilla_msg_PolicyWeights& w) {
  PolicyParams p;
  p.obs_dim = w.obs_dim;
  p.action_dim = w.action_dim;
  if (w.agents._length > 0) {
    p.hidden_activation = w.agents._buffer[0].hidden_activation;
    p.output_activation = w.agents._buffer[0].output_activation;
  }
  p.agents.resize(w.agents._length);
  for (uint32_t a = 0; a < w.agents._length; ++a) {
    const flotilla_msg_AgentPolicy& ap = w.agents._buffer[a];
    for (uint32_t l = 0; l < ap.layers._length; ++l) {
      const flotilla_msg_Layer& s = ap.layers._buffer[l];
      DenseLayer d;
      d.rows = s.rows;
      d.cols = s.cols;
      d.kind = s.kind;
      d.offset = s.offset;
      d.count = s.count;
      d.weight.assign(s.weight._buffer, s.weight._buffer + s.weight._length);
      d.bias.assign(s.bias._buffer, s.bias._buffer + s.bias._length);
      p.agents[a].push_back(std::move(d));
    }
  }
  return p;
}

}  // namespace flotilla::dds
