// Command-line options shared by the node processes and `firefleet launch`: DDS domain and
// profile (Boost.Program_options; kept out of firefleet_dds so that library needs no Boost).
#pragma once

#include <string>
#include <vector>

#include <boost/program_options.hpp>

#include "runtime/dds/participant.h"

namespace firefleet::dds {

// Adds --domain, --profile, --profile-name, --faults, --secure, --security-dir and, unless
// `with_discovery_server` is false (launch and bench-dds start their own server), --discovery-server,
// bound to `out`.
void AddDdsOptions(boost::program_options::options_description& desc, ParticipantOptions& out,
                   bool with_discovery_server = true);

// The options of AddDdsOptions as argv words, parsed back to the same values: --domain and
// --profile-name always; --profile, --faults and --security-dir only when set (unset, the
// process falls back to its environment); --secure when true.
std::vector<std::string> DdsArgs(const ParticipantOptions& o);

// Equal in every field AddDdsOptions sets (not the name, identity or writer partition, which
// no option sets).
bool SameDdsOptions(const ParticipantOptions& a, const ParticipantOptions& b);

// Runs `body` and turns exceptions into one clear stderr line and exit status 1 (2 for bad
// options), as every firefleet executable does.
int RunMain(const char* program, int (*body)(int, char**), int argc, char** argv);

}  // namespace firefleet::dds
