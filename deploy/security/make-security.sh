#!/usr/bin/env bash
# Makes everything firefleet's DDS Security deployment needs, with openssl:
#   - one CA (ECDSA P-256) that signs the identities and the permissions documents,
#   - one identity (certificate + key) per process: fire_server, base_station, observer
#     (launch / monitor / recorder, read-only), agent_0 .. agent_{N-1},
#   - governance.xml (authentication required, discovery and RTPS protection, every topic with
#     read/write access control and AES-GCM encrypted payloads), signed -> governance.smime,
#   - one permissions document per identity, signed -> permissions_<name>.smime:
#       fire_server  publishes world/*, sensor/camera, sensor/step_input, radio/fire_alert and
#                    radio/frame; reads agent + station topics
#       base_station publishes station/*; reads station/refill_request
#       agent_K      publishes radio/beacon, agent/*, station/refill_request only in DDS partition
#                    "agent_K", so no other identity can publish as agent K
#       observer     reads everything, publishes nothing
#
# Usage: deploy/security/make-security.sh OUT_DIR [AGENTS=10] [DOMAIN=any]
set -euo pipefail
umask 077  # private keys readable by this user only

out=${1:?usage: make-security.sh OUT_DIR [AGENTS] [DOMAIN]}
agents=${2:-10}
domain=${3:-}
[[ "$agents" =~ ^[0-9]+$ ]] && [ "$agents" -ge 1 ] && [ "$agents" -le 1000 ] ||
  { echo "make-security.sh: error: AGENTS must be 1..1000, got '$agents'" >&2; exit 1; }
command -v openssl >/dev/null || { echo "make-security.sh: error: openssl not found" >&2; exit 1; }
mkdir -p "$out"
cd "$out"
days=3650
not_before=$(date -u -d "-1 day" +%Y-%m-%dT%H:%M:%S)
not_after=$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)
if [ -n "$domain" ]; then domains="<id>$domain</id>"; else domains="<id_range><min>0</min><max>232</max></id_range>"; fi

# ---- CA ----------------------------------------------------------------------------------------
if [ ! -f ca.pem ]; then
  openssl ecparam -name prime256v1 -genkey -noout -out ca_key.pem 2>/dev/null
  openssl req -x509 -new -key ca_key.pem -sha256 -days "$days" -out ca.pem \
    -subj "/C=US/O=firefleet/CN=firefleet CA" 2>/dev/null
fi

identity() {
  local name=$1
  [ -f "${name}_cert.pem" ] && return
  openssl ecparam -name prime256v1 -genkey -noout -out "${name}_key.pem" 2>/dev/null
  openssl req -new -key "${name}_key.pem" -out "${name}.csr" \
    -subj "/C=US/O=firefleet/CN=$name" 2>/dev/null
  openssl x509 -req -in "${name}.csr" -CA ca.pem -CAkey ca_key.pem -CAcreateserial \
    -sha256 -days "$days" -out "${name}_cert.pem" 2>/dev/null
  rm -f "${name}.csr"
}

sign() {  # sign FILE.xml -> FILE.smime with the CA (the permissions CA is the same CA)
  openssl smime -sign -in "$1.xml" -text -out "$1.smime" -signer ca.pem -inkey ca_key.pem 2>/dev/null
}

# ---- governance ----------------------------------------------------------------------------------
cat > governance.xml <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains>$domains</domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>firefleet/*</topic_expression>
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
sign governance

# ---- permissions ---------------------------------------------------------------------------------
topics() { for t in "$@"; do echo "              <topic>$t</topic>"; done; }
rule() {  # rule publish|subscribe "PARTITIONS (space-separated) or empty" topics...
  local kind=$1 part=$2
  shift 2
  echo "          <$kind>"
  echo "            <topics>"
  topics "$@"
  echo "            </topics>"
  if [ -n "$part" ]; then
    local names
    read -r -a names <<< "$part"  # split on spaces, no globbing ('*' stays '*')
    echo -n "            <partitions>"
    for p in "${names[@]}"; do echo -n "<partition>$p</partition>"; done
    echo "</partitions>"
  fi
  echo "          </$kind>"
}
permissions() {  # permissions NAME RULES...
  local name=$1 rules=$2
  cat > "permissions_${name}.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="${name}_grant">
      <subject_name>CN=${name},O=firefleet,C=US</subject_name>
      <validity>
        <not_before>${not_before}</not_before>
        <not_after>${not_after}</not_after>
      </validity>
      <allow_rule>
        <domains>$domains</domains>
$rules
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
XML
  sign "permissions_${name}"
}

agent_topics=(firefleet/radio/beacon firefleet/agent/command firefleet/agent/status firefleet/station/refill_request firefleet/robot/pose)
world_topics=(firefleet/world/tick firefleet/world/forest firefleet/world/result firefleet/sensor/camera firefleet/sensor/step_input firefleet/radio/fire_alert firefleet/radio/frame)
station_topics=(firefleet/station/refill_grant firefleet/station/info)

# Fast DDS 2.9 checks an endpoint against the first allow_rule naming its topic, and every one
# of the endpoint's partitions against the partitions of ALL that rule's publish (or subscribe)
# elements; a publish/subscribe without <partitions> allows only the default partition. So
# each identity publishes in exactly one partition (its own name), and reads with "*", which
# covers the readers' partitions "" and "*" (runtime/dds/participant.cc).
identity fire_server
# fire_server's camera writers publish in one partition per agent, camera_K (runtime/dds/topics.h).
permissions fire_server "$(rule publish 'fire_server camera_*' "${world_topics[@]}"; rule subscribe '*' "${agent_topics[@]}" "${station_topics[@]}")"
identity base_station
permissions base_station "$(rule publish base_station "${station_topics[@]}"; rule subscribe '*' firefleet/world/tick firefleet/world/result firefleet/station/refill_request firefleet/agent/status firefleet/radio/beacon)"
identity observer
permissions observer "$(rule subscribe '*' 'firefleet/*')"
for ((k = 0; k < agents; ++k)); do
  identity "agent_$k"
  permissions "agent_$k" "$(rule publish "agent_$k" "${agent_topics[@]}"; rule subscribe '*' "${world_topics[@]}" "${station_topics[@]}" firefleet/radio/beacon firefleet/robot/pose)"
done
rm -f ca.srl
echo "make-security.sh: wrote CA, governance and $((agents + 3)) identities to $out" >&2
