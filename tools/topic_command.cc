// firefleet topic list | echo TOPIC | hz TOPIC: what `ros2 topic` does, for a firefleet domain.
// `list` prints the topics that DDS discovery finds (built-in discovery: every remote writer
// and reader announced to an ordinary participant), one line per topic with its type and its
// numbers of writers and readers; `echo` prints the samples of one topic as JSON lines; `hz`
// prints its rate once a second. Every sample is decoded and checked before it is printed: one
// that does not decode is counted and named on stderr (rate-limited), never printed or trusted.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "runtime/core/check.h"
#include "runtime/dds/stop_signal.h"
#include "tools/commands.h"
#include "tools/viz/dds/participant_options.h"
#include "tools/viz/dds/sample_json.h"
#include "tools/viz/dds/topic_bridge.h"
#include "tools/world_options.h"

namespace firefleet::tools {
namespace {

using Clock = std::chrono::steady_clock;

constexpr const char* kUsage =
    "usage: firefleet topic list [options]\n"
    "       firefleet topic echo TOPIC [options]\n"
    "       firefleet topic hz TOPIC [options]\n"
    "list: the topics DDS discovery finds on the domain, one line each: name, type, writers, "
    "readers.\n"
    "echo: the samples of TOPIC, one JSON object per line.\n"
    "hz: the rate of TOPIC, once a second.\n"
    "`firefleet topic VERB --help` lists the options of each.";

// Sleeps in slices until `until` or a stop signal; returns false when stopped.
bool SleepUntil(const dds::StopSignal& stop, Clock::time_point until) {
  while (!stop.stop() && Clock::now() < until) {
    std::this_thread::sleep_for(std::min<Clock::duration>(until - Clock::now(), std::chrono::milliseconds(50)));
  }
  return !stop.stop();
}

// The firefleet topic called `name`; throws with the list of topics otherwise.
int TopicOrThrow(const std::string& name) {
  const int topic = viz::TopicIndex(name);
  if (topic >= 0) return topic;
  std::string known;
  for (const viz::TopicSpec& t : viz::AllTopics()) known += (known.empty() ? "" : ", ") + t.name;
  FIREFLEET_THROW("unknown topic '", name, "' (firefleet topics: ", known, ")");
}

// `s` with every byte outside printable ASCII replaced by '?'.
std::string Printable(std::string s) {
  for (char& c : s) {
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7F) c = '?';
  }
  return s;
}

// The TOPIC right after the verb (argv[1]), unless that is an option.
std::string PositionalTopic(int argc, char** argv) {
  return argc >= 2 && argv[1][0] != '-' ? argv[1] : "";
}

int RunList(int argc, char** argv) {
  dds::ParticipantOptions dds_options;
  dds_options.name = "firefleet_topic";
  double wait_s = 2.0;
  bool verbose = false;
  po::options_description desc("topic list options");
  viz::AddParticipantOptions(desc, dds_options);
  // clang-format off
  desc.add_options()
      ("wait", po::value(&wait_s)->default_value(2.0),
       "listen to discovery for S seconds before printing")
      ("verbose,v", po::bool_switch(&verbose),
       "also the QoS and the participants of each topic's writers and readers");
  // clang-format on
  po::variables_map vm;
  if (!ParseCommandLine(argc, argv, desc,
                        "usage: firefleet topic list [options]\n"
                        "The topics DDS discovery finds on the domain, one line each: name, type, "
                        "writers, readers (this tool's own participant has none).",
                        vm)) {
    return 0;
  }
  FIREFLEET_THROW_UNLESS(wait_s >= 0 && wait_s <= 600, "--wait must be 0..600 s, got ", wait_s);
  dds::StopSignal stop;
  dds::Participant participant(dds_options);
  if (!SleepUntil(stop, Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(wait_s)))) {
    return 0;
  }
  struct Topic {
    std::set<std::string> types;
    int writers = 0, readers = 0;
    std::set<std::string> writer_names, reader_names, qos;
  };
  std::map<std::string, Topic> topics;
  for (const dds::DiscoveredEndpoint& e : participant.Discovered()) {
    // Names come from the wire: a topic whose name is not printable ASCII is left out, and other
    // names are printed with '?' for such bytes, so that no name can drive the terminal.
    if (e.topic.empty() || Printable(e.topic) != e.topic) continue;
    Topic& t = topics[e.topic];
    t.types.insert(Printable(e.type));
    (e.writer ? t.writers : t.readers) += 1;
    (e.writer ? t.writer_names : t.reader_names).insert(e.participant.empty() ? "?" : Printable(e.participant));
    t.qos.insert(std::string(e.writer ? "writer " : "reader ") + (e.reliable ? "reliable" : "best-effort") +
                 (e.transient_local ? " transient-local" : " volatile"));
  }
  for (const auto& [name, t] : topics) {
    std::string types;
    for (const std::string& ty : t.types) types += (types.empty() ? "" : ",") + ty;
    std::printf("%-36s %-34s writers: %d  readers: %d\n", name.c_str(), types.c_str(), t.writers,
                t.readers);
    if (verbose) {
      auto join = [](const std::set<std::string>& s) {
        std::string out;
        for (const std::string& x : s) out += (out.empty() ? "" : ", ") + x;
        return out;
      };
      std::printf("    qos: %s\n    writers in: %s\n    readers in: %s\n", join(t.qos).c_str(),
                  join(t.writer_names).c_str(), join(t.reader_names).c_str());
    }
  }
  if (topics.empty()) std::fprintf(stderr, "topic list: no topic found on domain %d\n", dds_options.domain_id);
  return 0;
}

// Options shared by echo and hz.
struct Listen {
  dds::ParticipantOptions dds_options;
  std::string topic;
  double duration_s = 0;
  bool any_source = false;
};

// Parses `firefleet topic VERB TOPIC [options]` with the verb's own options in `desc` plus the
// DDS ones and --duration. Returns the topic's index, or nullopt when --help or the like was
// answered. Throws for a missing or unknown TOPIC.
std::optional<int> ParseListen(int argc, char** argv, const char* verb, po::options_description& desc,
                               const std::string& usage, Listen& l) {
  l.dds_options.name = std::string("firefleet_topic_") + verb;
  l.topic = PositionalTopic(argc, argv);
  viz::AddParticipantOptions(desc, l.dds_options);
  desc.add_options()("duration", po::value(&l.duration_s)->default_value(0),
                     "stop after S seconds (0 = at Ctrl-C or when done)")
      ("any-source", po::bool_switch(&l.any_source),
       "show samples of fire_server's and base_station's topics from every participant (by "
       "default only from the one each topic is bound to, as the nodes do)");
  po::variables_map vm;
  const int skip = l.topic.empty() ? 0 : 1;  // argv[1] is TOPIC: leave it out of the options
  std::vector<char*> args = {argv[0]};
  for (int i = 1 + skip; i < argc; ++i) args.push_back(argv[i]);
  if (!ParseCommandLine(static_cast<int>(args.size()), args.data(), desc, usage, vm)) return std::nullopt;
  FIREFLEET_THROW_UNLESS(!l.topic.empty(), "topic ", verb, " needs a TOPIC (see firefleet topic list)");
  FIREFLEET_THROW_UNLESS(l.duration_s >= 0, "--duration must be >= 0, got ", l.duration_s);
  return TopicOrThrow(l.topic);
}

// Runs `on_sample(cdr, now)` for every sample of `l.topic` until Ctrl-C, the duration, or
// on_sample returns false; calls `tick(now)` at least every 100 ms.
template <typename OnSample, typename Tick>
void ListenLoop(const Listen& l, int topic, OnSample&& on_sample, Tick&& tick) {
  dds::StopSignal stop;
  dds::Participant participant(l.dds_options);
  viz::TopicTap tap(participant, 256, {topic}, l.any_source);
  const Clock::time_point start = Clock::now();
  bool more = true;
  bool told_bound = l.any_source;
  while (more && !stop.stop()) {
    const std::uint64_t seen = participant.waker().generation();
    tap.Drain([&](int, const std::array<std::uint8_t, 16>&, const std::vector<std::uint8_t>& cdr) {
      if (more) more = on_sample(cdr, Clock::now());
    });
    if (!told_bound && tap.server_bound()) {
      // From here on fire_server's topics are taken only from the participant heard first.
      std::fprintf(stderr, "topic: bound fire_server's topics to the first participant heard\n");
      told_bound = true;
    }
    const Clock::time_point now = Clock::now();
    tick(now);
    if (l.duration_s > 0 && now - start >= std::chrono::duration<double>(l.duration_s)) break;
    participant.waker().WaitUntil(seen, now + std::chrono::milliseconds(100));
  }
  if (tap.refused() > 0) {
    std::fprintf(stderr, "topic: dropped %lld samples not from the topic's owner (--any-source shows them)\n",
                 tap.refused());
  }
}

// One stderr line per bad sample, at most 5.
void ReportBad(const std::string& topic, std::int64_t bad, size_t bytes) {
  if (bad <= 5) {
    std::fprintf(stderr, "topic: rejected a sample on %s that is not a valid %s (%zu bytes)%s\n",
                 topic.c_str(), viz::AllTopics()[viz::TopicIndex(topic)].type.c_str(), bytes,
                 bad == 5 ? "; no more such lines" : "");
  }
}

int RunEcho(int argc, char** argv) {
  Listen l;
  std::int64_t count = 0;
  po::options_description desc("topic echo options");
  desc.add_options()("count", po::value(&count)->default_value(0),
                     "stop after N samples (0 = no limit)");
  const std::optional<int> parsed =
      ParseListen(argc, argv, "echo", desc,
                  "usage: firefleet topic echo TOPIC [options]\n"
                  "Prints every sample of TOPIC as one JSON object per line (the IDL fields by "
                  "name).",
                  l);
  if (!parsed) return 0;
  FIREFLEET_THROW_UNLESS(count >= 0, "--count must be >= 0, got ", count);
  const int topic = *parsed;
  std::int64_t printed = 0, bad = 0;
  ListenLoop(
      l, topic,
      [&](const std::vector<std::uint8_t>& cdr, Clock::time_point) {
        const std::optional<nlohmann::json> j = viz::SampleToJson(topic, cdr);
        if (!j) {
          ReportBad(l.topic, ++bad, cdr.size());
          return true;
        }
        std::cout << j->dump() << '\n' << std::flush;
        return count == 0 || ++printed < count;
      },
      [](Clock::time_point) {});
  return 0;
}

int RunHz(int argc, char** argv) {
  Listen l;
  int window = 1000;
  po::options_description desc("topic hz options");
  desc.add_options()("window", po::value(&window)->default_value(1000),
                     "rates over the last N samples");
  const std::optional<int> parsed =
      ParseListen(argc, argv, "hz", desc,
                  "usage: firefleet topic hz TOPIC [options]\n"
                  "Prints, once a second, the rate at which samples of TOPIC arrive over the last "
                  "--window samples: mean rate, min / max / std dev of the gaps.",
                  l);
  if (!parsed) return 0;
  FIREFLEET_THROW_UNLESS(window >= 2 && window <= 1'000'000, "--window must be 2..1000000, got ", window);
  const int topic = *parsed;
  std::deque<Clock::time_point> arrivals;
  std::int64_t total = 0, bad = 0, reported = 0;
  Clock::time_point next_report = Clock::now() + std::chrono::seconds(1);
  ListenLoop(
      l, topic,
      [&](const std::vector<std::uint8_t>& cdr, Clock::time_point now) {
        if (!viz::SampleToJson(topic, cdr)) {
          ReportBad(l.topic, ++bad, cdr.size());
          return true;
        }
        arrivals.push_back(now);
        if (static_cast<int>(arrivals.size()) > window) arrivals.pop_front();
        ++total;
        return true;
      },
      [&](Clock::time_point now) {
        if (now < next_report) return;
        next_report += std::chrono::seconds(1);
        if (total == reported && total > 0) {
          std::printf("%s: no new samples (%lld in all)\n", l.topic.c_str(), static_cast<long long>(total));
        } else if (arrivals.size() < 2) {
          std::printf("%s: no rate yet (%lld samples)\n", l.topic.c_str(), static_cast<long long>(total));
        } else {
          double sum = 0, sum2 = 0, lo = 1e300, hi = 0;
          for (size_t i = 1; i < arrivals.size(); ++i) {
            const double gap = std::chrono::duration<double>(arrivals[i] - arrivals[i - 1]).count();
            sum += gap;
            sum2 += gap * gap;
            lo = std::min(lo, gap);
            hi = std::max(hi, gap);
          }
          const double n = static_cast<double>(arrivals.size() - 1);
          const double mean = sum / n;
          const double sd = std::sqrt(std::max(0.0, sum2 / n - mean * mean));
          std::printf("%s: average rate %.3f Hz  min %.6f s  max %.6f s  std dev %.6f s  window %zu\n",
                      l.topic.c_str(), mean > 0 ? 1.0 / mean : 0.0, lo, hi, sd, arrivals.size());
        }
        reported = total;
        std::fflush(stdout);
      });
  return 0;
}

}  // namespace

int RunTopic(int argc, char** argv) {
  const std::string verb = argc >= 2 ? argv[1] : "";
  if (verb.empty()) {
    std::fprintf(stderr, "%s\n", kUsage);
    return 2;
  }
  if (verb == "--help" || verb == "-h") {
    std::printf("%s\n", kUsage);
    return 0;
  }
  if (verb == "--version") {
    std::printf("%s\n", VersionText());
    return 0;
  }
  FIREFLEET_THROW_UNLESS(verb[0] != '-', "topic: the verb (list, echo or hz) comes first, then '",
                         verb, "' and the other options");
  // The verb's own command line: "firefleet topic VERB" then what follows it.
  std::string name = std::string(argv[0]) + " " + verb;
  std::vector<char*> args = {name.data()};
  for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
  const int n = static_cast<int>(args.size());
  if (verb == "list") return RunList(n, args.data());
  if (verb == "echo") return RunEcho(n, args.data());
  if (verb == "hz") return RunHz(n, args.data());
  FIREFLEET_THROW("unknown topic command '", verb, "' (expected list, echo or hz)");
}

}  // namespace firefleet::tools
