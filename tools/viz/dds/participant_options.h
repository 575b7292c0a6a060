// The DDS options of the viz commands (record, replay, monitor): domain and XML profile.
#pragma once

#include <boost/program_options.hpp>

#include "runtime/dds/participant.h"

namespace firefleet::viz {

// Adds --domain, --profile, --profile-name and --discovery-server, bound to `out`.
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
       "launch` prints it)");
  // clang-format on
}

}  // namespace firefleet::viz
