#!/usr/bin/env bash
# Makes the DDS Security material for one Flotilla deployment in DIR:
#   ca.pem, ca.key            the CA that signs identities, governance and permissions
#   governance.p7s            every flotilla_* topic: discovery, liveliness, metadata and
#                             data encrypted and authenticated (AES-GCM); no unauthenticated
#                             participants; everything else denied
#   ROLE.cert.pem, ROLE.key.pem, ROLE.permissions.p7s   for ROLE in learner, actor, monitor:
#     learner  publishes flotilla_weights and flotilla_learner_status, reads
#              flotilla_transitions and flotilla_actor_status
#     actor    the reverse
#     monitor  reads the two status topics only (flotilla top)
# Usage: deploy/security/make-certs.sh DIR [DAYS]   (DAYS: validity, default 365)
# Give each host only its role's three files plus ca.pem and governance.p7s; keep ca.key
# off the cluster.
set -euo pipefail

usage() { sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//'; }
[ "$#" -ge 1 ] || { usage >&2; exit 2; }
case "$1" in -h | --help) usage; exit 0 ;; esac
DIR="$1"
DAYS="${2:-365}"
[[ "$DAYS" =~ ^[1-9][0-9]*$ ]] || { echo "make-certs: DAYS must be a positive number, got '$DAYS'" >&2; exit 2; }
command -v openssl >/dev/null || { echo "make-certs: openssl not found (apt-get install openssl)" >&2; exit 1; }
mkdir -p "$DIR"
cd "$DIR"
umask 077

# Permissions are valid as long as the certificates (DDS Security dates are UTC).
NOT_BEFORE="$(date -u -d "-1 day" +%Y-%m-%dT%H:%M:%S)"  # a day of clock skew
NOT_AFTER="$(date -u -d "+$DAYS days" +%Y-%m-%dT%H:%M:%S)"
DOMAINS="<domains><id_range><min>0</min><max>230</max></id_range></domains>"

key() { openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$1" 2>/dev/null; }
sign() { openssl smime -sign -in "$1" -text -out "$2" -signer ca.pem -inkey ca.key; }

if [ ! -f ca.pem ]; then
  key ca.key
  openssl req -x509 -new -key ca.key -sha256 -days "$DAYS" -subj "/O=Flotilla/CN=Flotilla CA" \
    -out ca.pem
fi

cat >governance.xml <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      $DOMAINS
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
XML
sign governance.xml governance.p7s

topics() { for t in "$@"; do printf '<topic>%s</topic>' "$t"; done; }
rule() {  # rule publish|subscribe TOPIC...
  local kind="$1"
  shift
  [ "$#" -gt 0 ] || return 0
  printf '<%s><topics>%s</topics><partitions><partition>*</partition></partitions></%s>' \
    "$kind" "$(topics "$@")" "$kind"
}

role() {  # role NAME "PUBLISHED TOPICS" "READ TOPICS"
  local name="$1" subject="/O=Flotilla/CN=flotilla-$1"
  key "$name.key.pem"
  openssl req -new -key "$name.key.pem" -subj "$subject" -out "$name.csr"
  openssl x509 -req -in "$name.csr" -CA ca.pem -CAkey ca.key -CAcreateserial -days "$DAYS" \
    -sha256 -out "$name.cert.pem" 2>/dev/null
  rm -f "$name.csr"
  # shellcheck disable=SC2086
  cat >"$name.permissions.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="flotilla_$name">
      <subject_name>CN=flotilla-$name,O=Flotilla</subject_name>
      <validity><not_before>$NOT_BEFORE</not_before><not_after>$NOT_AFTER</not_after></validity>
      <allow_rule>
        $DOMAINS
        $(rule publish $2)
        $(rule subscribe $3)
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
XML
  sign "$name.permissions.xml" "$name.permissions.p7s"
}

role learner "flotilla_weights flotilla_learner_status" "flotilla_transitions flotilla_actor_status"
role actor "flotilla_transitions flotilla_actor_status" "flotilla_weights flotilla_learner_status"
role monitor "" "flotilla_learner_status flotilla_actor_status"
chmod 644 ./*.pem ./*.p7s ./*.xml
chmod 600 ./*.key.pem ca.key
echo "make-certs: CA, governance and the learner, actor and monitor identities in $PWD (valid $DAYS days)"
