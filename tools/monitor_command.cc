// firefleet monitor: a live terminal view of a running deployment from another terminal: the
// lattice with the agents, each agent's tank and state, steps per second, who is alive and
// message-loss counters. An ordinary DDS participant; it only reads.
#include <unistd.h>

#include <chrono>
#include <cstdio>

#include "runtime/core/check.h"
#include "runtime/dds/stop_signal.h"
#include "tools/commands.h"
#include "tools/viz/dds/monitor_state.h"
#include "tools/viz/dds/participant_options.h"
#include "tools/viz/dds/topic_bridge.h"
#include "tools/world_options.h"

namespace firefleet::tools {

int RunMonitor(int argc, char** argv) {
  dds::ParticipantOptions dds_options;
  dds_options.name = "firefleet_monitor";
  double hz = 4.0;
  double duration_s = 0.0;
  bool no_colour = false;
  bool until_result = false;
  viz::MonitorOptions mo;
  po::options_description desc("monitor options");
  viz::AddParticipantOptions(desc, dds_options);
  // clang-format off
  desc.add_options()
      ("hz", po::value(&hz)->default_value(4.0), "screen refreshes per second")
      ("duration", po::value(&duration_s)->default_value(0), "stop after S seconds (0 = at Ctrl-C)")
      ("until-result", po::bool_switch(&until_result),
       "stop 1 s after the result of the last episode")
      ("rows", po::value(&mo.max_rows)->default_value(50), "at most this many lattice rows")
      ("no-colour", po::bool_switch(&no_colour), "no ANSI colours");
  // clang-format on
  po::variables_map vm;
  if (!ParseCommandLine(argc, argv, desc,
                        "usage: firefleet monitor [options]\n"
                        "Shows a running deployment live: lattice and agents, tanks, steps/s, "
                        "who is alive, message loss.",
                        vm)) {
    return 0;
  }
  FIREFLEET_THROW_UNLESS(hz > 0 && hz <= 100, "--hz must be in (0, 100], got ", hz);
  FIREFLEET_THROW_UNLESS(duration_s >= 0, "--duration must be >= 0, got ", duration_s);
  FIREFLEET_THROW_UNLESS(mo.max_rows >= 5 && mo.max_rows <= 1000, "--rows must be 5..1000, got ",
                         mo.max_rows);
  const bool tty = isatty(STDOUT_FILENO);
  mo.colour = tty && !no_colour;

  dds::StopSignal stop;
  dds::Participant participant(dds_options);
  viz::TopicTap tap(participant, 64);
  viz::MonitorState state(mo);
  const int result_topic = viz::TopicIndex(dds::kResultTopic);

  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  auto seconds = [&](Clock::time_point t) { return std::chrono::duration<double>(t - start).count(); };
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / hz));
  Clock::time_point next_draw = start;
  std::optional<Clock::time_point> last_result_at;
  auto sink = [&](int topic, const std::array<std::uint8_t, 16>&, const std::vector<std::uint8_t>& cdr) {
    state.OnSample(topic, cdr, seconds(Clock::now()));
    if (until_result && topic == result_topic) {
      msg::EpisodeResult r;
      if (viz::DecodeSample(cdr, &r) && r.last()) last_result_at = Clock::now();
    }
  };
  auto draw = [&](Clock::time_point now) {
    for (size_t i = 0; i < viz::AllTopics().size(); ++i) {
      state.SetMatched(static_cast<int>(i), tap.matched(static_cast<int>(i)));
    }
    state.SetNotOwner(tap.refused());
    const std::string screen = state.Screen(seconds(now));
    // Home, draw, clear what is left of an older, longer screen.
    std::fputs(tty ? "\033[H" : "\n", stdout);
    std::string body;
    for (char ch : screen) {
      if (ch == '\n' && tty) body += "\033[K";
      body += ch;
    }
    std::fputs(body.c_str(), stdout);
    if (tty) std::fputs("\033[J", stdout);
    std::fflush(stdout);
  };
  if (tty) std::fputs("\033[2J", stdout);
  while (!stop.stop()) {
    const std::uint64_t seen = participant.waker().generation();
    tap.Drain(sink);
    const Clock::time_point now = Clock::now();
    if (now >= next_draw) {
      draw(now);
      next_draw = now + period;
    }
    if (duration_s > 0 && seconds(now) >= duration_s) break;
    if (last_result_at && now - *last_result_at >= std::chrono::seconds(1)) break;
    participant.waker().WaitUntil(seen, std::min(next_draw, now + std::chrono::milliseconds(50)));
  }
  tap.Drain(sink);
  draw(Clock::now());
  return 0;
}

}  // namespace firefleet::tools
