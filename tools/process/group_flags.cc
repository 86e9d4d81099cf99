#include "tools/process/group_flags.h"

#include <cctype>
#include <cstdlib>
#include <string>

namespace flotilla::tools {
namespace {

// The decimal number `text` is, if it is one that fits an int.
bool ParseCount(const std::string& text, int* out) {
  if (text.empty() || text.size() > 9) return false;
  for (char c : text) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  }
  *out = std::atoi(text.c_str());
  return true;
}

}  // namespace

void AddGroupFlags(CLI::App& app, GroupFlags* flags) {
  app.add_option("--rank", flags->rank,
                 "this learner's rank in its group of learner.replicas (default: "
                 "$FLOTILLA_RANK, else the number ending the host name, as a StatefulSet "
                 "pod's ordinal)")
      ->envname("FLOTILLA_RANK")
      ->check(CLI::Range(0, 63));
  app.add_option("--group-store", flags->store,
                 "HOST:PORT of the group's rendezvous store, which rank 0 hosts (on rank 0, "
                 "port 0 picks a free one and prints it in a \"group\" record; or "
                 "$FLOTILLA_GROUP_STORE)")
      ->envname("FLOTILLA_GROUP_STORE")
      ->capture_default_str();
  app.add_option("--group-bind", flags->bind,
                 "the address this rank's gradient all-reduces use: its host's address on the "
                 "group's network (or $FLOTILLA_GROUP_BIND)")
      ->envname("FLOTILLA_GROUP_BIND")
      ->capture_default_str();
  app.add_option("--group-timeout", flags->timeout_s,
                 "seconds to wait for every rank to join, and for each all-reduce: a rank "
                 "silent that long stops the group")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
}

bool ParseStore(const std::string& text, GroupPlace* place) {
  const size_t colon = text.find_last_of(':');
  int port = -1;
  if (colon == std::string::npos || colon == 0 || !ParseCount(text.substr(colon + 1), &port) ||
      port > 65535) {
    return false;
  }
  place->store_host = text.substr(0, colon);
  place->store_port = static_cast<uint16_t>(port);
  return true;
}

Result<GroupPlace> ResolveGroupPlace(const GroupFlags& flags, int replicas,
                                     const std::string& host) {
  GroupPlace place;
  place.rank = flags.rank;
  if (place.rank < 0) {
    const size_t dash = host.find_last_of('-');
    if (dash == std::string::npos || !ParseCount(host.substr(dash + 1), &place.rank)) {
      return Status::BadInput("--rank: required with learner.replicas " + std::to_string(replicas) +
                              " (host name '" + host +
                              "' does not end in -N, and FLOTILLA_RANK is not set)");
    }
  }
  if (place.rank >= replicas) {
    return Status::BadInput("--rank: " + std::to_string(place.rank) +
                            " is not below learner.replicas " + std::to_string(replicas));
  }
  if (!ParseStore(flags.store, &place)) {
    return Status::BadInput("--group-store: '" + flags.store +
                            "' is not HOST:PORT (e.g. learner-0.flotilla-learner:29500)");
  }
  if (place.store_port == 0 && place.rank != 0) {
    return Status::BadInput("--group-store: rank " + std::to_string(place.rank) +
                            " needs the port rank 0 printed, not 0");
  }
  return place;
}

}  // namespace flotilla::tools
