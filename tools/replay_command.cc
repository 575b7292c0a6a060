// firefleet replay: publishes a recording back on its topics, with the recorded timing scaled
// by --speed, so that monitors, renderers and recorders can consume it as if it were live.
#include <chrono>
#include <cstdio>
#include <thread>

#include "runtime/core/check.h"
#include "runtime/dds/stop_signal.h"
#include "tools/commands.h"
#include "tools/viz/dds/participant_options.h"
#include "tools/viz/dds/topic_bridge.h"
#include "tools/viz/recording.h"
#include "tools/world_options.h"

namespace firefleet::tools {

int RunReplay(int argc, char** argv) {
  dds::ParticipantOptions dds_options;
  dds_options.name = "firefleet_replay";
  std::string in;
  double speed = 1.0;
  double wait_s = 5.0;
  double linger_s = 1.0;
  po::options_description desc("replay options");
  viz::AddParticipantOptions(desc, dds_options);
  // clang-format off
  desc.add_options()
      ("in,i", po::value(&in), "recording file (from firefleet record)")
      ("speed", po::value(&speed)->default_value(1.0),
       "time scale: 1 = as recorded, 4 = four times faster, 0 = as fast as possible (a flood: "
       "readers lose samples)")
      ("wait", po::value(&wait_s)->default_value(5.0),
       "wait up to S seconds for a reader on every recorded topic before starting")
      ("linger", po::value(&linger_s)->default_value(1.0),
       "keep the writers S seconds after the last sample so that reliable readers catch up");
  // clang-format on
  po::variables_map vm;
  if (!ParseCommandLine(argc, argv, desc,
                        "usage: firefleet replay --in FILE [options]\n"
                        "Publishes every sample of a recording on its topic (use a domain of its "
                        "own: commands are replayed too).",
                        vm)) {
    return 0;
  }
  FIREFLEET_THROW_UNLESS(!in.empty(), "--in is required");
  FIREFLEET_THROW_UNLESS(speed >= 0, "--speed must be >= 0, got ", speed);
  FIREFLEET_THROW_UNLESS(wait_s >= 0 && linger_s >= 0, "--wait and --linger must be >= 0");

  const viz::RecordingReader recording(in);
  // Map the recording's topics onto ours; unknown topics are skipped with a note.
  std::vector<int> to_ours;
  std::vector<bool> used(viz::AllTopics().size(), false);
  for (const viz::RecordedTopic& t : recording.topics()) {
    const int i = viz::TopicIndex(t.name);
    if (i < 0 || viz::AllTopics()[i].type != t.type) {
      std::fprintf(stderr, "replay: skipping topic %s (%s): not a topic of this build\n",
                   t.name.c_str(), t.type.c_str());
    }
    to_ours.push_back(i >= 0 && viz::AllTopics()[i].type == t.type ? i : -1);
  }
  std::vector<std::int64_t> counts(recording.topics().size(), 0);
  recording.ForEach([&](const viz::RecordedSample& s) {
    ++counts[s.topic];
    return true;
  });
  for (size_t i = 0; i < counts.size(); ++i) {
    if (counts[i] > 0 && to_ours[i] >= 0) used[to_ours[i]] = true;
  }

  dds::StopSignal stop;
  dds::Participant participant(dds_options);
  viz::TopicPlayer player(participant, 5000);

  using Clock = std::chrono::steady_clock;
  const Clock::time_point wait_until = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                          std::chrono::duration<double>(wait_s));
  while (!stop.stop() && Clock::now() < wait_until) {
    bool all = true;
    for (size_t i = 0; i < used.size(); ++i) all = all && (!used[i] || player.matched(static_cast<int>(i)) > 0);
    if (all) {
      // Our writers know the readers now; give the readers a moment to know our writers too,
      // or they would drop the first samples (best-effort) or ask for them late.
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }

  const Clock::time_point start = Clock::now();
  std::int64_t published = 0, refused = 0;
  std::int64_t first_ns = -1;
  recording.ForEach([&](const viz::RecordedSample& s) {
    if (stop.stop()) return false;
    const int topic = to_ours[s.topic];
    if (topic < 0) return true;
    if (first_ns < 0) first_ns = s.t_ns;
    if (speed > 0) {
      const auto due = start + std::chrono::duration_cast<Clock::duration>(
                                   std::chrono::nanoseconds(s.t_ns - first_ns) / speed);
      while (!stop.stop() && Clock::now() < due) {
        std::this_thread::sleep_until(std::min(due, Clock::now() + std::chrono::milliseconds(100)));
      }
    }
    if (player.Publish(topic, s.data)) {
      ++published;
    } else {
      ++refused;
    }
    return true;
  });
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  // Reliable readers may still be catching up: wait (bounded) until they acknowledged it all.
  const auto acks_until = Clock::now() + std::chrono::seconds(10);
  for (size_t i = 0; i < used.size() && !stop.stop(); ++i) {
    if (!used[i]) continue;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(acks_until - Clock::now());
    if (left.count() > 0) player.WaitForAcks(static_cast<int>(i), static_cast<int>(left.count()));
  }
  const Clock::time_point linger_end = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                          std::chrono::duration<double>(linger_s));
  while (!stop.stop() && Clock::now() < linger_end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::printf("replayed: %lld samples in %.2f s\nrefused: %lld\n", static_cast<long long>(published),
              wall, static_cast<long long>(refused));
  return refused == 0 ? 0 : 1;
}

}  // namespace firefleet::tools
