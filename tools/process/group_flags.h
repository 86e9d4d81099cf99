#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <string>

#include "common/status.h"

namespace flotilla::tools {

// The flags that place a flotilla-learner in its data-parallel group (learner.replicas > 1):
// its rank, the rendezvous store that rank 0 hosts, the address its collectives use and how
// long it waits for the others.
struct GroupFlags {
  int rank = -1;  // -1: the number that ends the host name
  std::string store = "127.0.0.1:29500";
  std::string bind = "127.0.0.1";
  double timeout_s = 30;
};
void AddGroupFlags(CLI::App& app, GroupFlags* flags);

// Where this process stands in a group of `replicas`.
struct GroupPlace {
  int rank = 0;
  std::string store_host;
  uint16_t store_port = 0;
};

// "HOST:PORT" (port 0..65535) into place's store_host and store_port; false if it is not one.
bool ParseStore(const std::string& text, GroupPlace* place);

// Resolves the flags (a rank of -1 from the host name, as a StatefulSet's pods are named:
// learner-0, learner-1, ...). Errors name the flag and the fix.
Result<GroupPlace> ResolveGroupPlace(const GroupFlags& flags, int replicas,
                                     const std::string& host);

}  // namespace flotilla::tools
