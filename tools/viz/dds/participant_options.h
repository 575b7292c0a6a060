// The DDS options of the viz commands (record, replay, monitor): domain and XML profile.
#pragma once

#include <boost/program_options.hpp>

#include "runtime/dds/participant.h"

namespace firefleet::viz {

// Adds --domain, --profile, --profile-name, --discovery-server and --ros2-names, bound to `out`.
inline void AddParticipantOptions(boost::program_options::options_description& desc,
                                  dds::ParticipantOptions& out) {
  namespace po = boost::program_options;
  // clang-format off
  desc.add_options()
      ("domain", po::value(&out.domain_id)->default_value(0), "DDS domain id (0..232)")
      ("profile", po::value(&out.profile_file),
       "Fast DDS XML profile file (default: $FIREFLEET_DDS_PROFILE or the shipped local profile)")
      ("profile-name", po::value(&out.profile_name)->default_value(dds::kDefaultProfileName),
       "participant profile in that file")
      ("discovery-server", po::value(&out.discovery_server),
       "HOST:PORT of the Discovery Server the fleet discovers through (a large `firefleet "
       "launch` prints it)")
      ("ros2-names", po::bool_switch(&out.ros2_names),
       "read and write the fleet under ROS 2's DDS names (topics rt/firefleet/..., types "
       "firefleet_msgs::msg::dds_::<Type>_), as a fleet started with --ros2-names");
  // clang-format on
}

}  // namespace firefleet::viz
