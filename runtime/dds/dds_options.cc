#include "runtime/dds/dds_options.h"

#include <cstdio>
#include <exception>

#include "runtime/core/check.h"

namespace firefleet::dds {

namespace po = boost::program_options;

void AddDdsOptions(po::options_description& desc, ParticipantOptions& out,
                   bool with_discovery_server) {
  // clang-format off
  desc.add_options()
      ("domain", po::value(&out.domain_id)->default_value(0), "DDS domain id (0..232)")
      ("profile", po::value(&out.profile_file),
       "Fast DDS XML profile file (default: $FIREFLEET_DDS_PROFILE; else, installed, "
       "/etc/firefleet/firefleet_local.xml; else the source tree's)")
      ("profile-name", po::value(&out.profile_name)->default_value(kDefaultProfileName),
       "participant profile in that file (firefleet_local | firefleet_shm | firefleet_ds_client "
       "| firefleet_multihost of the multi-host template)")
      ("faults", po::value(&out.faults)->default_value(""),
       "inject faults on every RTPS message sent: delay=MS,jitter=MS,loss=PCT,dup=PCT,seed=N "
       "(default: $FIREFLEET_FAULTS)")
      ("secure", po::bool_switch(&out.secure),
       "DDS Security: PKI-DH authentication, access control and AES-GCM encryption; each "
       "process authenticates as its role's identity in --security-dir (docs/security.md)")
      ("security-dir", po::value(&out.security_dir),
       "directory made by deploy/security/make-security.sh (CA, identities, signed governance "
       "and permissions); implies --secure (default: $FIREFLEET_SECURITY_DIR)")
      ("ros2-names", po::bool_switch(&out.ros2_names),
       "ROS 2's DDS names: topics rt/firefleet/..., types firefleet_msgs::msg::dds_::<Type>_ "
       "(ROS 2 tools then read the fleet; every process of a fleet must agree)");
  if (with_discovery_server) {
    desc.add_options()
        ("discovery-server", po::value(&out.discovery_server),
         "HOST:PORT: discover through the Fast DDS Discovery Server (id 0) there, as its "
         "client, instead of the profile's discovery (firefleet launch starts one for large "
         "fleets)");
  }
  // clang-format on
}

std::vector<std::string> DdsArgs(const ParticipantOptions& o) {
  std::vector<std::string> a = {"--domain", std::to_string(o.domain_id), "--profile-name",
                                o.profile_name};
  if (!o.profile_file.empty()) a.insert(a.end(), {"--profile", o.profile_file});
  if (!o.faults.empty()) a.insert(a.end(), {"--faults", o.faults});
  if (o.secure) a.push_back("--secure");
  if (!o.security_dir.empty()) a.insert(a.end(), {"--security-dir", o.security_dir});
  if (!o.discovery_server.empty()) a.insert(a.end(), {"--discovery-server", o.discovery_server});
  if (o.ros2_names) a.push_back("--ros2-names");
  return a;
}

bool SameDdsOptions(const ParticipantOptions& a, const ParticipantOptions& b) {
  return a.domain_id == b.domain_id && a.profile_file == b.profile_file &&
         a.profile_name == b.profile_name && a.faults == b.faults && a.secure == b.secure &&
         a.security_dir == b.security_dir && a.discovery_server == b.discovery_server &&
         a.ros2_names == b.ros2_names;
}

int RunMain(const char* program, int (*body)(int, char**), int argc, char** argv) {
  try {
    return body(argc, argv);
  } catch (const po::error& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, e.what());
    return 1;
  }
}

}  // namespace firefleet::dds
