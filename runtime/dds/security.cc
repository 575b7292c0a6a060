#include "runtime/dds/security.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "runtime/core/check.h"
#include "runtime/core/data_paths.h"

namespace firefleet::dds {

namespace fs = std::filesystem;

std::string IdentityForName(const std::string& participant_name) {
  if (participant_name == "fire_server" || participant_name == "base_station") {
    return participant_name;
  }
  const std::string agent = "uav_agent_";
  if (participant_name.rfind(agent, 0) == 0) {
    const std::string id = participant_name.substr(agent.size());
    if (AgentOfPartition("agent_" + id) >= 0) return "agent_" + id;
  }
  return "observer";
}

std::string WriterPartitionFor(const std::string& identity) {
  if (identity == "fire_server" || identity == "base_station") return identity;
  if (AgentOfPartition(identity) >= 0) return identity;
  return "";
}

int AgentOfPartition(const std::string& partition) {
  const std::string prefix = "agent_";
  if (partition.size() <= prefix.size() || partition.size() > prefix.size() + 9 ||
      partition.compare(0, prefix.size(), prefix) != 0) {
    return -1;
  }
  const std::string digits = partition.substr(prefix.size());
  if (digits.size() > 1 && digits[0] == '0') return -1;
  int value = 0;
  for (char c : digits) {
    if (c < '0' || c > '9') return -1;
    value = value * 10 + (c - '0');
  }
  return value;
}

std::string SecurityDirFromFlagOrEnv(const std::string& flag) {
  if (!flag.empty()) return flag;
  if (const char* env = std::getenv("FIREFLEET_SECURITY_DIR"); env != nullptr && *env != '\0') {
    return env;
  }
  return "";
}

namespace {

// `dir/name` as a file: URI, after checking that it is a readable file that starts like
// `expect` says (a PEM block or an S/MIME document).
std::string FileUri(const fs::path& dir, const std::string& name, const std::string& expect,
                    const std::string& what) {
  const fs::path path = fs::absolute(dir / name);
  std::ifstream in(path);
  FIREFLEET_THROW_UNLESS(in.good(), "DDS security: cannot read ", what, " '", path.string(),
                         "' (make the identities with deploy/security/make-security.sh DIR)");
  std::string head(4096, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  FIREFLEET_THROW_UNLESS(head.find(expect) != std::string::npos, "DDS security: ", what, " '",
                         path.string(), "' is not ",
                         expect == "MIME-Version" ? "an S/MIME signed document" : "a PEM file");
  return "file://" + path.string();
}

}  // namespace

std::vector<std::string> MissingSecurityFiles(const std::string& dir, const std::string& identity) {
  std::vector<std::string> missing;
  for (const std::string& name :
       {std::string("ca.pem"), identity + "_cert.pem", identity + "_key.pem",
        std::string("governance.smime"), "permissions_" + identity + ".smime"}) {
    std::error_code ec;
    if (!fs::is_regular_file(fs::path(dir) / name, ec)) missing.push_back(name);
  }
  return missing;
}

std::string MakeSecurityScript() {
  return core::FindSharedFile("security/make-security.sh", "deploy/security/make-security.sh");
}

std::vector<std::pair<std::string, std::string>> SecurityProperties(const std::string& dir,
                                                                    const std::string& identity) {
  FIREFLEET_THROW_UNLESS(!dir.empty(), "DDS security: no security directory given");
  std::error_code ec;
  FIREFLEET_THROW_UNLESS(fs::is_directory(dir, ec), "DDS security: '", dir,
                         "' is not a directory (make it with deploy/security/make-security.sh ",
                         dir, ")");
  const fs::path d(dir);
  const std::string pem = "-----BEGIN";
  const std::string smime = "MIME-Version";
  const std::string ca = FileUri(d, "ca.pem", pem, "the CA certificate");
  const std::string pki = "dds.sec.auth.builtin.PKI-DH.";
  const std::string acc = "dds.sec.access.builtin.Access-Permissions.";
  return {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {pki + "identity_ca", ca},
      {pki + "identity_certificate",
       FileUri(d, identity + "_cert.pem", pem, "the certificate of identity " + identity)},
      {pki + "private_key",
       FileUri(d, identity + "_key.pem", pem, "the private key of identity " + identity)},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {acc + "permissions_ca", ca},
      {acc + "governance", FileUri(d, "governance.smime", smime, "the signed governance")},
      {acc + "permissions", FileUri(d, "permissions_" + identity + ".smime", smime,
                                    "the signed permissions of identity " + identity)},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
}

}  // namespace firefleet::dds
