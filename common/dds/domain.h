#pragma once

#include <dds/dds.h>

#include <cstdint>
#include <string>
#include <utility>

#include "common/dds/security.h"
#include "common/status.h"

namespace flotilla::dds {

// ok, or "<call>: <dds_strretcode>" for a negative Cyclone return code.
Status Check(dds_return_t rc, const char* call);

// Owns one Cyclone entity handle and deletes it (and its children) on destruction.
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t handle) : handle_(handle) {}
  ~Entity() { Reset(); }
  Entity(Entity&& other) noexcept : handle_(std::exchange(other.handle_, 0)) {}
  Entity& operator=(Entity&& other) noexcept {
    if (this != &other) {
      Reset();
      handle_ = std::exchange(other.handle_, 0);
    }
    return *this;
  }
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;

  dds_entity_t get() const { return handle_; }
  void Reset() {
    if (handle_ > 0) dds_delete(handle_);
    handle_ = 0;
  }

 private:
  dds_entity_t handle_ = 0;
};

// Creates an entity from a Cyclone call's result: the handle, or the error naming `call`.
Result<Entity> Make(dds_entity_t rc, const char* call);

// One process's presence on a DDS domain: the domain, configured by this process, and one
// participant that every reader and writer of the process hangs off. Create one at the top
// of main and pass it down.
class Domain {
 public:
  // `configuration`: Cyclone configuration (file:// URIs and/or XML, as CYCLONEDDS_URI
  // holds it); empty = the built-in loopback-only one. Only the mains read the environment
  // and pass it here, so tests and libraries always get loopback unless they ask otherwise.
  // Errors name the failing call, e.g. a configuration Cyclone refused. With `security`,
  // the participant authenticates with that identity and encrypts as its governance says.
  static Result<Domain> Open(uint32_t domain_id, const std::string& configuration = "",
                             const SecurityIdentity* security = nullptr);

  dds_entity_t participant() const { return participant_.get(); }
  uint32_t id() const { return id_; }
  // "loopback (built-in ...)" or the configuration given.
  const std::string& configuration() const { return configuration_; }

 private:
  Entity domain_;  // only when we configured it; destroyed after the participant
  Entity participant_;
  uint32_t id_ = 0;
  std::string configuration_;
};

// The built-in loopback-only configuration (deploy/dds/loopback.xml, embedded at build).
const char* LoopbackConfig();

}  // namespace flotilla::dds
