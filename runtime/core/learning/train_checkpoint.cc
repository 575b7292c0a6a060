#include "runtime/core/learning/train_checkpoint.h"

#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>

#include "runtime/core/bytes.h"
#include "runtime/core/check.h"

namespace firefleet::learning {

namespace {

constexpr char kCheckpointMagic[8] = {'F', 'F', 'C', 'K', 'P', 'T', '0', '2'};

void PutPool(core::ByteWriter& b, const std::vector<Candidate>& pool) {
  b.Put<std::uint32_t>(static_cast<std::uint32_t>(pool.size()));
  for (const Candidate& cand : pool) {
    b.Put<double>(cand.score);
    b.Put<std::int32_t>(cand.run);
    b.Put<std::int32_t>(cand.episode);
    b.PutFloats(cand.params);
  }
}

std::vector<Candidate> GetPool(core::ByteReader& c) {
  std::vector<Candidate> pool(c.Get<std::uint32_t>());
  for (Candidate& cand : pool) {
    cand.score = c.Get<double>();
    cand.run = c.Get<std::int32_t>();
    cand.episode = c.Get<std::int32_t>();
    cand.params.resize(c.Get<std::uint64_t>());
    c.GetRaw(cand.params.data(), cand.params.size() * sizeof(float));
  }
  return pool;
}

void PutRecord(core::ByteWriter& b, const RunRecord& rec) {
  const RunRecord::State state =
      rec.state == RunRecord::kRunning && rec.snapshot.empty() ? RunRecord::kPending : rec.state;
  b.Put<std::int32_t>(state);
  if (state == RunRecord::kFinished) {
    PutPool(b, rec.pool);
    b.Put<std::int64_t>(rec.updates);
    b.PutFloats(rec.final_params);
  } else if (state == RunRecord::kRunning) {
    PutPool(b, rec.snapshot_pool);
    b.Put<std::uint64_t>(rec.snapshot.size());
    b.PutRaw(rec.snapshot.data(), rec.snapshot.size());
  } else {
    PutPool(b, {});
  }
}

void GetRecord(core::ByteReader& c, const std::string& path, RunRecord& rec) {
  const auto state = c.Get<std::int32_t>();
  FIREFLEET_THROW_UNLESS(state >= RunRecord::kPending && state <= RunRecord::kFinished,
                         "checkpoint ", path, ": bad run state ", state);
  rec.state = static_cast<RunRecord::State>(state);
  rec.pool = GetPool(c);
  if (rec.state == RunRecord::kFinished) {
    rec.updates = c.Get<std::int64_t>();
    rec.final_params.resize(c.Get<std::uint64_t>());
    c.GetRaw(rec.final_params.data(), rec.final_params.size() * sizeof(float));
  } else if (rec.state == RunRecord::kRunning) {
    rec.snapshot.resize(c.Get<std::uint64_t>());
    c.GetRaw(rec.snapshot.data(), rec.snapshot.size());
  }
}

// `bytes` to `path` through a temp file renamed over it.
void WriteAtomically(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    FIREFLEET_THROW_UNLESS(out.good(), "cannot write checkpoint ", tmp);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    FIREFLEET_THROW_UNLESS(out.good(), "error writing checkpoint ", tmp);
  }
  FIREFLEET_THROW_UNLESS(std::rename(tmp.c_str(), path.c_str()) == 0, "cannot rename ", tmp,
                         " to ", path);
}

}  // namespace

void SaveTrainCheckpoint(const std::string& path, std::uint64_t config_hash, double wall_s,
                         const std::vector<RunRecord>& records) {
  core::ByteWriter b;
  b.PutRaw(kCheckpointMagic, 8);
  b.Put<std::uint64_t>(config_hash);
  b.Put<double>(wall_s);
  b.Put<std::int32_t>(static_cast<std::int32_t>(records.size()));
  for (const RunRecord& rec : records) PutRecord(b, rec);
  b.Put<std::uint64_t>(core::Fnv1a64(b.bytes()));
  WriteAtomically(path, b.bytes());
}

bool LoadTrainCheckpoint(const std::string& path, std::uint64_t config_hash, TrainState& state) {
  std::ifstream in(path, std::ios::binary);
  if (!in.good()) return false;
  const std::vector<std::uint8_t> blob{std::istreambuf_iterator<char>(in),
                                       std::istreambuf_iterator<char>()};
  FIREFLEET_THROW_UNLESS(blob.size() >= 16, "checkpoint ", path, ": truncated");
  const std::span<const std::uint8_t> body = std::span<const std::uint8_t>(blob).first(blob.size() - 8);
  std::uint64_t stored = 0;
  std::memcpy(&stored, blob.data() + blob.size() - 8, 8);
  FIREFLEET_THROW_UNLESS(stored == core::Fnv1a64(body), "checkpoint ", path, ": checksum mismatch");
  core::ByteReader c(body, "checkpoint " + path);
  char magic[8];
  c.GetRaw(magic, 8);
  FIREFLEET_THROW_UNLESS(std::memcmp(magic, kCheckpointMagic, 8) == 0, "checkpoint ", path,
                         ": not a firefleet training checkpoint of this version");
  FIREFLEET_THROW_UNLESS(c.Get<std::uint64_t>() == config_hash, "checkpoint ", path,
                         ": written by a training with other hyper-parameters");
  TrainState read;
  read.wall_s = c.Get<double>();
  FIREFLEET_THROW_UNLESS(c.Get<std::int32_t>() == static_cast<std::int32_t>(state.records.size()),
                         "checkpoint ", path, ": another number of runs");
  read.records.resize(state.records.size());
  for (RunRecord& rec : read.records) GetRecord(c, path, rec);
  state = std::move(read);
  return true;
}

}  // namespace firefleet::learning
