// firefleet bridge --foxglove PORT: a live view of a running deployment in Foxglove. An
// ordinary DDS participant reads every firefleet topic (as the recorder does) and serves it over
// the Foxglove WebSocket protocol (tools/bridge/foxglove_ws_server.h) with the channels of an
// MCAP recording: every DDS topic with its ROS 2 .msg (or OMG IDL) schema and CDR messages as
// they came off the wire, plus the forest as foxglove.Grid and agents and station as
// foxglove.SceneUpdate in JSON
// (tools/viz/dds/foxglove_view.h). No authentication: it listens on 127.0.0.1 unless --address
// says otherwise.
#include <chrono>
#include <cstdio>

#include "runtime/core/check.h"
#include "runtime/dds/stop_signal.h"
#include "tools/bridge/foxglove_ws_server.h"
#include "tools/commands.h"
#include "tools/viz/dds/foxglove_view.h"
#include "tools/viz/dds/participant_options.h"
#include "tools/viz/dds/topic_bridge.h"
#include "tools/world_options.h"

namespace firefleet::tools {

int RunBridge(int argc, char** argv) {
  dds::ParticipantOptions dds_options;
  dds_options.name = "firefleet_bridge";
  int port = -1;
  std::string address = "127.0.0.1";
  double duration_s = 0;
  std::string schema_encoding = "ros2msg";
  po::options_description desc("bridge options");
  viz::AddParticipantOptions(desc, dds_options);
  // clang-format off
  desc.add_options()
      ("foxglove", po::value(&port), "serve the Foxglove WebSocket protocol on PORT (0 = any free port)")
      ("address", po::value(&address)->default_value("127.0.0.1"),
       "address to listen on (0.0.0.0 = every interface; there is no authentication)")
      ("duration", po::value(&duration_s)->default_value(0), "stop after S seconds (0 = at Ctrl-C)")
      ("schema-encoding", po::value(&schema_encoding)->default_value("ros2msg"),
       "the DDS topics' schemas: ros2msg (ROS 2 .msg text, read by every Foxglove-compatible "
       "viewer) or omgidl (the IDL files)");
  // clang-format on
  po::variables_map vm;
  if (!ParseCommandLine(argc, argv, desc,
                        "usage: firefleet bridge --foxglove PORT [options]\n"
                        "Serves every firefleet topic live to Foxglove (ws://ADDRESS:PORT, "
                        "subprotocol foxglove.websocket.v1), with the channels of an MCAP "
                        "recording.",
                        vm)) {
    return 0;
  }
  FIREFLEET_THROW_UNLESS(port >= 0, "--foxglove PORT is required");
  FIREFLEET_THROW_UNLESS(duration_s >= 0, "--duration must be >= 0, got ", duration_s);

  const viz::RawSchema raw_schema = viz::ParseRawSchema(schema_encoding);
  std::vector<bridge::WsChannel> channels;
  for (const viz::FoxgloveChannel& c : viz::FoxgloveChannels(raw_schema)) {
    channels.push_back({static_cast<std::uint32_t>(channels.size()), c.topic, c.encoding,
                        c.schema_name, c.schema, c.schema_encoding});
  }
  dds::StopSignal stop;  // before any thread exists
  bridge::FoxgloveWsServer server(address, port, "firefleet bridge", channels);
  dds::Participant participant(dds_options);
  viz::TopicTap tap(participant, 64);
  viz::FoxgloveView view;
  std::fprintf(stderr, "bridge: domain %d -> ws://%s:%d (%zu channels)\n", dds_options.domain_id,
               address.c_str(), server.port(), channels.size());
  std::printf("listening: ws://%s:%d\n", address.c_str(), server.port());
  std::fflush(stdout);

  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  std::int64_t samples = 0;
  while (!stop.stop()) {
    const std::uint64_t seen = participant.waker().generation();
    tap.Drain([&](int topic, const std::array<std::uint8_t, 16>&, const std::vector<std::uint8_t>& cdr) {
      ++samples;
      const auto stamp = static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                        std::chrono::system_clock::now().time_since_epoch())
                                                        .count());
      for (viz::FoxgloveView::Message& m : view.OnSample(topic, cdr, stamp)) {
        server.Publish(static_cast<std::uint32_t>(m.channel), stamp, std::move(m.data));
      }
      server.Publish(static_cast<std::uint32_t>(topic), stamp, cdr);
    });
    const Clock::time_point now = Clock::now();
    if (duration_s > 0 && now - start >= std::chrono::duration<double>(duration_s)) break;
    participant.waker().WaitUntil(seen, now + std::chrono::milliseconds(100));
  }
  std::printf("samples: %lld\nsent: %lld\ndropped: %lld\nrefused client messages: %lld\n"
              "rejected samples: %lld\nnot from the owner (dropped): %lld\n",
              static_cast<long long>(samples), static_cast<long long>(server.sent()),
              static_cast<long long>(server.dropped()), static_cast<long long>(server.refused()),
              static_cast<long long>(view.rejected()), tap.refused());
  return 0;
}

}  // namespace firefleet::tools
