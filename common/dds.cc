#include "common/dds.h"

#include <cstdlib>

#include "common/dds_loopback_xml.h"

namespace flotilla::dds {

Status Check(dds_return_t rc, const char* call) {
  if (rc >= 0) return Status::Ok();
  return Status::Error(std::string(call) + ": " + dds_strretcode(rc));
}

Result<Entity> Make(dds_entity_t rc, const char* call) {
  if (rc < 0) return Check(rc, call);
  return Entity(rc);
}

const char* LoopbackConfig() { return kLoopbackXml; }

Result<Domain> Domain::Open(uint32_t domain_id) {
  if (domain_id > 200) {
    return Status::Error("DDS domain " + std::to_string(domain_id) +
                         " is out of range: use 0..200 (ports are 7400 + 250 * domain)");
  }
  Domain d;
  d.id_ = domain_id;
  const char* uri = std::getenv("CYCLONEDDS_URI");
  if (uri == nullptr || *uri == '\0') {
    // Nothing leaves loopback unless the user passes a configuration of their own.
    const dds_entity_t dom = dds_create_domain(domain_id, kLoopbackXml);
    // PRECONDITION_NOT_MET: this process configured the domain already (a second Domain
    // object, as in tests); its configuration is the same one.
    if (dom < 0 && dom != DDS_RETCODE_PRECONDITION_NOT_MET) return Check(dom, "dds_create_domain");
    if (dom > 0) d.domain_ = Entity(dom);
    d.configuration_ = "loopback (built-in deploy/dds/loopback.xml)";
  } else {
    d.configuration_ = uri;
  }
  Result<Entity> p =
      Make(dds_create_participant(domain_id, nullptr, nullptr), "dds_create_participant");
  if (!p.ok()) return p.status();
  d.participant_ = std::move(p).value();
  return d;
}

}  // namespace flotilla::dds
