// DDS Security (OMG DDS-Security 1.1 as built into Fast DDS 2.9: builtin.PKI-DH authentication,
// builtin.Access-Permissions access control, builtin.AES-GCM-GMAC cryptography) for the firefleet
// participants, and the identity <-> DDS partition binding the permissions documents rely on.
//
// Identities (deploy/security/make-security.sh): fire_server, base_station, observer (every
// read-only tool and test participant), agent_K (the uav_agent with --id K). Each identity's
// writers publish in one DDS partition (WriterPartitionFor); readers subscribe to "" and "*" so
// that they match every writer. The permissions let agent_K publish the agent topics only in
// partition "agent_K", so with security on the partition of a matched writer is proof of which
// agent wrote it (SampleMeta::sender_agent, MaySpeakFor in participant.h).
//
// This file has no Fast DDS include: participant.cc turns SecurityProperties into participant
// properties.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace firefleet::dds {

// The profile a secure participant uses instead of the default firefleet_local (shared memory):
// UDP on 127.0.0.1 only. With Fast DDS 2.9.1, secure participants over the shared-memory
// transport left some pairs unmatched for good (3 of 3 ten-agent launches had 1-4 agents never
// ready); over UDP every pair matched (docs/security.md).
inline constexpr const char* kSecureDefaultProfileName = "firefleet_udp_only";

// The identity a participant named `participant_name` uses: "fire_server", "base_station",
// "agent_K" for "uav_agent_K", and "observer" for anything else.
std::string IdentityForName(const std::string& participant_name);

// The DDS partition the writers of `identity` publish in: "agent_K" for agent_K, "fire_server",
// "base_station"; "" (the default partition) for observer and unknown identities.
std::string WriterPartitionFor(const std::string& identity);

// K for a partition named exactly "agent_K" (K decimal, no sign, no leading zero), else -1.
int AgentOfPartition(const std::string& partition);

// The security directory: `flag` if non-empty, else $FIREFLEET_SECURITY_DIR, else "" (security
// off).
std::string SecurityDirFromFlagOrEnv(const std::string& flag);

// The files SecurityProperties needs for `identity` that are missing from `dir` (names).
std::vector<std::string> MissingSecurityFiles(const std::string& dir, const std::string& identity);

// make-security.sh: <share>/security/ when installed, else deploy/security/ of the source tree.
std::string MakeSecurityScript();

// The Fast DDS participant properties (dds.sec.*) that turn on authentication, access control
// and encryption for `identity` with the files make-security.sh wrote into `dir`:
//   ca.pem, <identity>_cert.pem, <identity>_key.pem, governance.smime,
//   permissions_<identity>.smime.
// Throws firefleet::Error naming the first missing or unreadable file.
std::vector<std::pair<std::string, std::string>> SecurityProperties(const std::string& dir,
                                                                    const std::string& identity);

}  // namespace firefleet::dds
