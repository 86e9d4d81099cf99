#pragma once

#include <dds/dds.h>

#include <string>

#include "common/status.h"

namespace flotilla::dds {

// One process's DDS Security identity from a directory made by deploy/security/make-certs.sh:
// the CA, the governance document and the role's certificate, key and permissions. Cyclone's
// built-in plugins (authentication, access control, cryptography) take them as participant
// properties, so one process may hold a secured and a plain participant side by side.
struct SecurityIdentity {
  std::string dir, role;
  std::string ca, cert, key, governance, permissions;  // absolute paths
};

// The identity of `role` (learner, actor or monitor) in `dir`. Checks what Cyclone would
// only report in its log: every file is there and readable, the certificate was signed by
// ca.pem, is valid now and matches the key. Errors name the file and what is wrong with it.
Result<SecurityIdentity> LoadSecurityIdentity(const std::string& dir, const std::string& role);

// Sets the dds.sec.* properties that make a participant created with `qos` use `id`.
void AddSecurityProperties(const SecurityIdentity& id, dds_qos_t* qos);

}  // namespace flotilla::dds
