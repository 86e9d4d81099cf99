#include "common/dds/domain.h"

#include "common/dds/loopback_xml.h"

namespace flotilla::dds {

Status Check(dds_return_t rc, const char* call) {
  if (rc >= 0) return Status::Ok();
  return Status::Transport(std::string(call) + ": " + dds_strretcode(rc));
}

Result<Entity> Make(dds_entity_t rc, const char* call) {
  if (rc < 0) return Check(rc, call);
  return Entity(rc);
}

const char* LoopbackConfig() { return kLoopbackXml; }

Result<Domain> Domain::Open(uint32_t domain_id, const std::string& configuration,
                            const SecurityIdentity* security) {
  if (domain_id > 200) {
    return Status::BadInput("DDS domain " + std::to_string(domain_id) +
                            " is out of range: use 0..200 (ports are 7400 + 250 * domain)");
  }
  Domain d;
  d.id_ = domain_id;
  // Nothing leaves loopback unless the caller passes a configuration of its own.
  const bool builtin = configuration.empty();
  const dds_entity_t dom =
      dds_create_domain(domain_id, builtin ? kLoopbackXml : configuration.c_str());
  // PRECONDITION_NOT_MET: this process configured the domain already (a second Domain
  // object, as in tests); its configuration is the same one.
  if (dom < 0 && dom != DDS_RETCODE_PRECONDITION_NOT_MET) return Check(dom, "dds_create_domain");
  if (dom > 0) d.domain_ = Entity(dom);
  d.configuration_ = builtin ? "loopback (built-in deploy/dds/loopback.xml)" : configuration;
  dds_qos_t* qos = nullptr;
  if (security != nullptr) {
    qos = dds_create_qos();
    AddSecurityProperties(*security, qos);
  }
  const dds_entity_t participant = dds_create_participant(domain_id, qos, nullptr);
  if (qos != nullptr) dds_delete_qos(qos);
  if (participant < 0 && security != nullptr) {
    return Check(participant, "dds_create_participant")
        .Prefixed("DDS Security refused the " + security->role + " identity in " + security->dir +
                  " (Cyclone's log above says why; remake it with "
                  "deploy/security/make-certs.sh): ");
  }
  Result<Entity> p = Make(participant, "dds_create_participant");
  if (!p.ok()) return p.status();
  d.participant_ = std::move(p).value();
  return d;
}

}  // namespace flotilla::dds
