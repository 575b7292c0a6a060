// Stand-ins for the commands that need DDS (record, replay, monitor, launch, campaign,
// bench-dds), in a build configured with
// FIREFLEET_WITH_DDS=OFF: each fails with one clear line.
#include "runtime/core/check.h"
#include "tools/commands.h"
#include "tools/viz/dds/recording_view.h"

namespace firefleet {
namespace tools {

int RunRecord(int, char**) {
  FIREFLEET_THROW("this firefleet was built without DDS (FIREFLEET_WITH_DDS=OFF)");
}
int RunReplay(int argc, char** argv) { return RunRecord(argc, argv); }
int RunMonitor(int argc, char** argv) { return RunRecord(argc, argv); }
int RunTopic(int argc, char** argv) { return RunRecord(argc, argv); }
int RunBridge(int argc, char** argv) { return RunRecord(argc, argv); }
int RunLaunch(int argc, char** argv) { return RunRecord(argc, argv); }
int RunCampaign(int argc, char** argv) { return RunRecord(argc, argv); }
int RunDdsBench(int argc, char** argv) { return RunRecord(argc, argv); }

}  // namespace tools

namespace viz {

std::vector<std::uint32_t> RecordedEpisodes(const RecordingReader&) {
  FIREFLEET_THROW("reading recordings needs DDS types; this firefleet was built "
                  "without DDS (FIREFLEET_WITH_DDS=OFF)");
}
EpisodeView ViewOfRecording(const RecordingReader& r, std::int64_t) {
  RecordedEpisodes(r);
  return {};
}
ProjectorView ProjectorOfRecording(const RecordingReader& r, const core::robots::Arena&,
                                   std::int64_t, std::int64_t*) {
  RecordedEpisodes(r);
  return {};
}

}  // namespace viz
}  // namespace firefleet
