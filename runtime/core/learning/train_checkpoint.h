// Training checkpoints: everything Train() needs to continue a training bit for bit, in one
// file written atomically (a temp file renamed over the old one).
//
// Layout (native byte order): magic "FFCKPT02", the hash of Describe(config) (a checkpoint is
// only read by the training that wrote it), the wall seconds trained so far, the number of runs,
// then per run its state and, by state, its validated candidates, its updates and final network
// (finished) or its learner snapshot (running); last the FNV-1a 64 of everything before it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace firefleet::learning {

// A validated network kept for the final selection.
struct Candidate {
  double score = 0.0;  // screening score
  int run = 0;
  int episode = 0;
  std::vector<float> params;
};

// What one run contributes, as the checkpoint stores it.
struct RunRecord {
  enum State : std::int32_t { kPending = 0, kRunning = 1, kFinished = 2 };
  State state = kPending;
  std::vector<Candidate> pool;         // this run's best validated networks
  std::int64_t updates = 0;            // finished: the run's gradient updates
  std::vector<float> final_params;     // finished last run: its final online network
  // Running: the run's learner state (Run::Save) and its pool at its last checkpoint.
  std::vector<std::uint8_t> snapshot;
  std::vector<Candidate> snapshot_pool;
};

// The state of a training as a checkpoint holds it.
struct TrainState {
  double wall_s = 0.0;             // seconds trained before this process
  std::vector<RunRecord> records;  // one per run
};

// Writes `records` to `path`. A running run is stored as of its last snapshot; one without a
// snapshot yet is stored pending (it starts over on resume). Throws firefleet::Error when the
// file cannot be written.
void SaveTrainCheckpoint(const std::string& path, std::uint64_t config_hash, double wall_s,
                         const std::vector<RunRecord>& records);

// Reads the checkpoint at `path` into `state` (whose records must have one entry per run);
// returns false, leaving `state` alone, when there is no such file. Throws firefleet::Error for
// a truncated or corrupt file, or one of another training (hash, runs).
bool LoadTrainCheckpoint(const std::string& path, std::uint64_t config_hash, TrainState& state);

}  // namespace firefleet::learning
