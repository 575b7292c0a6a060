// Fault injection inside Fast DDS: a transport chained on top of each of a participant's real
// transports (eprosima::fastdds::rtps::ChainingTransport) that, on the send side, drops RTPS
// messages, holds them for a delay plus jitter, or sends them twice. This kernel has no netem,
// so delay, jitter, duplication and the reordering that jitter causes come from here; loss can
// come from here or from nftables (deploy/faultlab/lab.sh).
//
// Selected per process by `--faults SPEC` on every node (runtime/dds/dds_options.h) or by the
// environment variable FIREFLEET_FAULTS=SPEC, which child processes inherit, e.g.
//   FIREFLEET_FAULTS="delay=50,jitter=20,loss=5,dup=1,seed=7" build/bin/firefleet launch ...
// Only the .cc files of runtime/dds include Fast DDS; this header does not.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

namespace eprosima::fastdds::dds {
class DomainParticipantQos;
}  // namespace eprosima::fastdds::dds

namespace firefleet::dds {

// What to do to every RTPS message a participant sends.
struct FaultSpec {
  int delay_ms = 0;        // every message held this long before it is sent
  int jitter_ms = 0;       // plus a uniform extra delay in [0, jitter_ms] (reorders messages)
  double loss = 0.0;       // fraction of messages dropped, 0..1 (SPEC gives percent)
  double duplicate = 0.0;  // fraction of messages sent twice, 0..1 (SPEC gives percent)
  std::uint64_t seed = 1;  // seed of the fault draws (mixed with the process id)

  // True when the spec changes nothing (then no transport is chained at all).
  bool Empty() const { return delay_ms == 0 && jitter_ms == 0 && loss == 0 && duplicate == 0; }
};

// Parses "delay=MS,jitter=MS,loss=PCT,dup=PCT,seed=N" (any subset, any order; "" = no faults).
// Throws firefleet::Error naming the bad field or value.
FaultSpec ParseFaultSpec(const std::string& spec);

// The spec in the SPEC syntax ("" for an empty spec).
std::string ToString(const FaultSpec& spec);

// Counters of one participant's fault transports (all of its chained transports together).
struct FaultCounters {
  std::uint64_t sent = 0;        // messages handed to the real transport (duplicates included)
  std::uint64_t dropped = 0;     // messages dropped on purpose
  std::uint64_t delayed = 0;     // messages that went through the delay queue
  std::uint64_t duplicated = 0;  // extra copies sent
};

// Shared by the chained transports of one participant and its owner: counters, and Stop(),
// which the owner calls before deleting the participant so that no held message is sent through
// a sender resource Fast DDS is about to destroy.
class FaultControl {
 public:
  explicit FaultControl(const FaultSpec& spec);
  ~FaultControl();
  FaultControl(const FaultControl&) = delete;
  FaultControl& operator=(const FaultControl&) = delete;

  const FaultSpec& spec() const;
  FaultCounters counters() const;
  // Drops every held message and makes later sends go straight through; waits for a send in
  // progress to finish. Idempotent.
  void Stop();

  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

// Wraps every user transport of `qos` in a fault transport driven by `spec` and returns the
// control object (null when `spec` is empty: `qos` is left alone). Throws firefleet::Error when
// the profile relies on Fast DDS's builtin transports (nothing to chain on explicitly).
std::shared_ptr<FaultControl> ChainFaultTransports(const FaultSpec& spec,
                                                   eprosima::fastdds::dds::DomainParticipantQos& qos);

// The spec of this process: `flag` when non-empty, else $FIREFLEET_FAULTS, else none.
FaultSpec FaultSpecFromFlagOrEnv(const std::string& flag);

}  // namespace firefleet::dds
