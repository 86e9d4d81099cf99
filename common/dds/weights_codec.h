#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/policy_params.h"
#include "common/status.h"
#include "idl/messages.h"

namespace flotilla::dds {

// The PolicyWeights topic's codec: both the learner's and the actors' side of it.

// Checksum over version, shapes, activations and parameters.
uint64_t PolicyChecksum(const flotilla_msg_PolicyWeights& w);

// Points `msg` at `params` and `run` (no copy: both must outlive msg; msg owns nothing) and
// stamps version and checksum. `layers` is scratch storage that must outlive msg too.
void FillPolicyMessage(const PolicyParams& params, const std::string& run, uint64_t version,
                       std::vector<flotilla_msg_AgentPolicy>* agents,
                       std::vector<std::vector<flotilla_msg_Layer>>* layers,
                       flotilla_msg_PolicyWeights* msg);

// Ok when `w` is for `run`, matches `shape`, holds only finite numbers, known activations
// and the right checksum; otherwise the error says which.
Status ValidatePolicy(const flotilla_msg_PolicyWeights& w, const std::string& run,
                      const PolicyShape& shape);

// Copies a validated message into owned arrays.
PolicyParams ParamsFromMessage(const flotilla_msg_PolicyWeights& w);

}  // namespace flotilla::dds
