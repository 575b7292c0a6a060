// firefleet record: an ordinary DDS participant that subscribes to every firefleet topic and
// stores every sample, with its arrival time, in one file: MCAP (the default; OMG IDL schemas,
// CDR messages and Foxglove channels, tools/viz/mcap_recording.h) or SQLite
// (tools/viz/recording.h). Robot poses are checked and thinned first
// (tools/viz/dds/pose_filter.h).
#include <chrono>
#include <cstdio>
#include <map>
#include <set>
#include <memory>
#include <optional>

#include "runtime/core/check.h"
#include "runtime/core/robots/arena.h"
#include "runtime/dds/stop_signal.h"
#include "runtime/mcap/mcap_format.h"
#include "tools/commands.h"
#include "tools/viz/dds/foxglove_view.h"
#include "tools/viz/dds/participant_options.h"
#include "tools/viz/dds/pose_filter.h"
#include "tools/viz/dds/topic_bridge.h"
#include "tools/viz/mcap_recording.h"
#include "tools/viz/recording.h"
#include "tools/world_options.h"

namespace firefleet::tools {

int RunRecord(int argc, char** argv) {
  dds::ParticipantOptions dds_options;
  dds_options.name = "firefleet_record";
  std::string out;
  double duration_s = 0;
  bool until_result = false;
  bool overwrite = false;
  int commit_ms = -1;
  std::string format;
  std::string compression = "zstd";
  std::string schema_encoding = "ros2msg";
  int chunk_kb = 1024;
  std::string arena_file;
  double pose_hz = 10.0;
  bool quiet_lines = false;
  po::options_description desc("record options");
  viz::AddParticipantOptions(desc, dds_options);
  // clang-format off
  desc.add_options()
      ("out,o", po::value(&out), "recording file to create")
      ("format", po::value(&format),
       "mcap (Foxglove, rosbag2: CDR messages, zstd/lz4 chunks) or sqlite "
       "(default: sqlite for a FILE ending in .db, .sqlite or .sqlite3, else mcap)")
      ("schema-encoding", po::value(&schema_encoding)->default_value("ros2msg"),
       "MCAP: the DDS topics' schemas, ros2msg (ROS 2 .msg text, read by every Foxglove-compatible "
       "viewer) or omgidl (the IDL files)")
      ("compression", po::value(&compression)->default_value("zstd"),
       "MCAP chunk compression: zstd, lz4 or none")
      ("chunk-kb", po::value(&chunk_kb)->default_value(1024),
       "MCAP: write a chunk once it holds this many KiB (and at every commit)")
      ("duration", po::value(&duration_s)->default_value(0), "stop after S seconds (0 = at SIGINT/SIGTERM)")
      ("until-result", po::bool_switch(&until_result),
       "stop after the result of the last episode (EpisodeResult.last), its final tick and 1 s "
       "without samples (at most 10 s after the result)")
      ("commit-ms", po::value(&commit_ms),
       "commit interval (SQLite: a transaction, default 200; MCAP: a chunk, default 1000): a "
       "killed recorder loses at most this much")
      ("overwrite", po::bool_switch(&overwrite), "replace an existing file")
      ("arena", po::value(&arena_file),
       "arena INI file (deploy/arenas/): robot poses outside it are rejected, and it is stored in "
       "the recording for `render --projector`")
      ("pose-hz", po::value(&pose_hz)->default_value(10.0),
       "keep at most this many robot poses per robot and simulated second, plus every pose that "
       "starts a step or a goal (0 = keep every pose)")
      ("quiet", po::bool_switch(&quiet_lines), "no status lines on stderr (errors still are)");
  // clang-format on
  po::variables_map vm;
  if (!ParseCommandLine(argc, argv, desc,
                        "usage: firefleet record --out FILE [options]\n"
                        "Subscribes to every firefleet topic and stores every sample with its "
                        "arrival time in FILE (MCAP unless --format sqlite).",
                        vm)) {
    return 0;
  }
  FIREFLEET_THROW_UNLESS(!out.empty(), "--out is required");
  FIREFLEET_THROW_UNLESS(duration_s >= 0, "--duration must be >= 0, got ", duration_s);
  if (format.empty()) format = viz::LooksLikeSqliteName(out) ? "sqlite" : "mcap";
  FIREFLEET_THROW_UNLESS(format == "mcap" || format == "sqlite",
                         "--format must be mcap or sqlite, got '", format, "'");
  const bool mcap = format == "mcap";
  const viz::RawSchema raw_schema = viz::ParseRawSchema(schema_encoding);
  if (commit_ms < 0) commit_ms = mcap ? 1000 : 200;
  FIREFLEET_THROW_UNLESS(commit_ms >= 1 && commit_ms <= 60000, "--commit-ms must be 1..60000, got ",
                         commit_ms);
  FIREFLEET_THROW_UNLESS(chunk_kb >= 1 && chunk_kb <= 1024 * 1024, "--chunk-kb must be 1..1048576, got ",
                         chunk_kb);
  mcap::WriterOptions mcap_options;
  mcap_options.compression = mcap::ParseCompression(compression);
  mcap_options.chunk_bytes = static_cast<size_t>(chunk_kb) * 1024;
  mcap_options.library = "firefleet record";

  std::optional<core::robots::Arena> arena;
  std::vector<std::pair<std::string, std::string>> meta = {
      {"domain", std::to_string(dds_options.domain_id)},
      {"profile_name", dds_options.profile_name},
      {"recorder", "firefleet record"},
      {"pose_hz", std::to_string(pose_hz)}};
  if (!arena_file.empty()) {
    arena = core::robots::LoadArenaFile(arena_file);
    meta.emplace_back("arena_file", arena_file);
    meta.emplace_back("arena_ini", core::robots::ArenaToIni(*arena));
  }
  viz::PoseFilter poses(arena, pose_hz);

  const std::vector<viz::TopicSpec>& topics = viz::AllTopics();
  // One of the two writers; topic i of AllTopics() is the writer's topic/channel i, and the
  // MCAP file's Foxglove channels follow them (viz::FoxgloveChannels()).
  std::unique_ptr<viz::RecordingWriter> sqlite_writer;
  std::unique_ptr<viz::McapRecordingWriter> mcap_writer;
  viz::FoxgloveView foxglove_view;
  if (mcap) {
    mcap_writer = std::make_unique<viz::McapRecordingWriter>(out, meta, overwrite, mcap_options);
    for (const viz::FoxgloveChannel& c : viz::FoxgloveChannels(raw_schema)) {
      if (c.dds_topic >= 0) {
        mcap_writer->AddTopic(c.topic, c.dds_type, c.schema_name, c.schema_encoding, c.schema);
      } else {
        mcap_writer->AddChannel(c.topic, c.encoding, c.schema_name, c.schema_encoding, c.schema);
      }
    }
    mcap_writer->Flush();
  } else {
    sqlite_writer = std::make_unique<viz::RecordingWriter>(out, meta, overwrite);
    for (const viz::TopicSpec& t : topics) sqlite_writer->AddTopic(t.name, t.type);
    sqlite_writer->Commit();
  }
  auto commit = [&] {
    if (mcap_writer) mcap_writer->Flush();
    if (sqlite_writer) sqlite_writer->Commit();
  };
  auto samples = [&] { return mcap_writer ? mcap_writer->samples() : sqlite_writer->samples(); };

  dds::StopSignal stop;  // before any DDS thread exists
  dds::Participant participant(dds_options);
  viz::TopicTap tap(participant, 1000);
  const int result_topic = viz::TopicIndex(dds::kResultTopic);
  const int tick_topic = viz::TopicIndex(dds::kTickTopic);
  const int pose_topic = viz::TopicIndex(dds::kPoseTopic);

  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  Clock::time_point last_commit = start, last_report = start;
  std::optional<Clock::time_point> last_result_at;
  Clock::time_point last_sample_at = start;
  // The last episode and its final step, from its result; the highest tick seen of it.
  std::int64_t last_episode = -1, tau_final = -1;
  std::map<std::uint32_t, std::int64_t> tick_tau;  // highest tick per episode
  // Every step's tick of the last episode that came in: the recording says what it missed.
  std::map<std::uint32_t, std::set<std::int64_t>> ticks_seen;
  std::vector<std::int64_t> per_topic(topics.size(), 0);
  auto sink = [&](int topic, const std::array<std::uint8_t, 16>& guid,
                  const std::vector<std::uint8_t>& cdr) {
    const Clock::time_point now = Clock::now();
    last_sample_at = now;
    if (topic == pose_topic && !poses.Keep(cdr)) return;
    const std::int64_t t_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(now - start).count();
    if (mcap_writer) {
      mcap_writer->Append(topic, t_ns, cdr.data(), cdr.size());
      const std::uint64_t stamp = mcap_writer->start_ns() + static_cast<std::uint64_t>(t_ns);
      for (const viz::FoxgloveView::Message& m : foxglove_view.OnSample(topic, cdr, stamp)) {
        mcap_writer->Append(m.channel, t_ns, m.data.data(), m.data.size());
      }
    } else {
      sqlite_writer->Append(topic, t_ns, guid.data(), guid.size(), cdr.data(), cdr.size());
    }
    ++per_topic[topic];
    if (until_result && topic == result_topic) {
      msg::EpisodeResult r;
      if (viz::DecodeSample(cdr, &r) && r.last()) {
        last_result_at = now;
        last_episode = r.episode();
        tau_final = r.tau_final();
      }
    }
    if (until_result && topic == tick_topic) {
      msg::WorldTick t;
      if (viz::DecodeSample(cdr, &t)) {
        auto [it, added] = tick_tau.emplace(t.episode(), t.tau());
        if (!added) it->second = std::max<std::int64_t>(it->second, t.tau());
        if (t.tau() >= 0) ticks_seen[t.episode()].insert(t.tau());
      }
    }
  };
  if (!quiet_lines) {
    std::fprintf(stderr, "record: domain %d -> %s (%zu topics)\n", dds_options.domain_id,
                 out.c_str(), topics.size());
  }
  while (!stop.stop()) {
    const std::uint64_t seen = participant.waker().generation();
    tap.Drain(sink);
    const Clock::time_point now = Clock::now();
    if (now - last_commit >= std::chrono::milliseconds(commit_ms)) {
      commit();
      last_commit = now;
    }
    if (!quiet_lines && now - last_report >= std::chrono::seconds(2)) {
      std::fprintf(stderr, "record: %lld samples, %.1f s\n", static_cast<long long>(samples()),
                   std::chrono::duration<double>(now - start).count());
      last_report = now;
    }
    if (duration_s > 0 && now - start >= std::chrono::duration<double>(duration_s)) break;
    // After the last result: stop once the final tick of that episode is in (results and ticks
    // come from different writers, so either may arrive first) and every topic has been quiet
    // for a second (late repairs of reliable samples still arrive); at most 10 s after it.
    if (last_result_at) {
      const auto it = tick_tau.find(static_cast<std::uint32_t>(last_episode));
      const bool complete = it != tick_tau.end() && it->second >= tau_final;
      const bool quiet = now - std::max(*last_result_at, last_sample_at) >= std::chrono::seconds(1);
      if ((complete && quiet) || now - *last_result_at >= std::chrono::seconds(10)) break;
    }
    participant.waker().WaitUntil(seen, std::min(now + std::chrono::milliseconds(50),
                                                 last_commit + std::chrono::milliseconds(commit_ms)));
  }
  tap.Drain(sink);
  if (mcap_writer) {
    mcap_writer->Close();
  } else {
    sqlite_writer->Commit();
  }
  std::int64_t recorded = 0;  // DDS samples (the MCAP file also has the derived messages)
  for (std::int64_t n : per_topic) recorded += n;
  const std::int64_t derived = samples() - recorded;
  std::printf("recording: %s\nformat: %s\nsamples: %lld\nnot from the owner (dropped): %lld\n",
              out.c_str(), format.c_str(), static_cast<long long>(recorded), tap.refused());
  if (mcap_writer) {
    std::printf("foxglove messages: %lld  (rejected samples: %lld)\nchunks: %u\n",
                static_cast<long long>(derived), static_cast<long long>(foxglove_view.rejected()),
                mcap_writer->chunks());
  }
  if (until_result && last_episode >= 0) {
    // Steps 0..tau_final of the last episode each publish a tick; a missing one is a step the
    // recording does not hold (a recorder starved or discovered late).
    const auto& seen = ticks_seen[static_cast<std::uint32_t>(last_episode)];
    const long long missed = std::max<long long>(0, tau_final + 1 - static_cast<long long>(seen.size()));
    std::printf("missed steps: %lld of %lld\n", missed, static_cast<long long>(tau_final + 1));
    if (missed > 0) {
      std::fprintf(stderr, "record: warning: the recording misses %lld of the %lld steps of episode "
                   "%lld (their ticks never arrived): it is incomplete\n", missed,
                   static_cast<long long>(tau_final + 1), static_cast<long long>(last_episode));
    }
  }
  for (size_t i = 0; i < topics.size(); ++i) {
    if (per_topic[i] > 0) std::printf("  %-36s %lld\n", topics[i].name.c_str(), static_cast<long long>(per_topic[i]));
  }
  if (poses.decimator().kept() + poses.decimator().dropped() + poses.rejects().total() +
          poses.undecodable() > 0) {
    std::printf("poses: kept %lld  thinned %lld  rejected %u (%s)  undecodable %lld\n",
                static_cast<long long>(poses.decimator().kept()),
                static_cast<long long>(poses.decimator().dropped()), poses.rejects().total(),
                poses.rejects().Summary().c_str(), static_cast<long long>(poses.undecodable()));
  }
  return 0;
}

}  // namespace firefleet::tools
