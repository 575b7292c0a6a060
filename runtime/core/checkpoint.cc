#include "runtime/core/checkpoint.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>

#include "runtime/core/bytes.h"
#include "runtime/core/check.h"

namespace firefleet::core {
namespace {

constexpr char kMagic[4] = {'F', 'F', 'W', 'C'};
constexpr std::uint32_t kVersion = 1;
// Largest lattice / team a checkpoint may describe (matches the config limits).
constexpr std::int64_t kMaxCells = 4'000'000;
constexpr std::int64_t kMaxAgents = 10000;

}  // namespace

WorldCheckpoint CaptureCheckpoint(const World& world, std::uint32_t episode, std::uint64_t seed) {
  WorldCheckpoint c;
  c.episode = episode;
  c.seed = seed;
  c.tau = world.tau();
  c.t = world.t();
  c.drops = world.drops();
  c.rng = world.rng().state();
  c.height = world.forest().height();
  c.width = world.forest().width();
  c.poses.assign(world.poses().begin(), world.poses().end());
  c.cells = world.forest().cells();
  return c;
}

void RestoreCheckpoint(const WorldCheckpoint& c, World& world) {
  FIREFLEET_THROW_UNLESS(c.height == world.forest().height() && c.width == world.forest().width(),
                         "checkpoint is for a ", c.height, " x ", c.width, " forest, the world is ",
                         world.forest().height(), " x ", world.forest().width());
  FIREFLEET_THROW_UNLESS(static_cast<int>(c.poses.size()) == world.num_agents(), "checkpoint has ",
                         c.poses.size(), " agents, the world ", world.num_agents());
  world.mutable_forest().Restore(c.cells, c.t);
  world.rng().set_state(c.rng);
  world.Restore(c.tau, c.poses, c.drops);
}

std::vector<std::uint8_t> SerializeCheckpoint(const WorldCheckpoint& c) {
  ByteWriter w;
  for (const char ch : kMagic) w.Put(ch);
  w.Put(kVersion);
  w.Put(c.episode);
  w.Put(c.seed);
  w.Put(c.tau);
  w.Put(c.t);
  w.Put(c.drops);
  for (const std::uint64_t s : c.rng) w.Put(s);
  w.Put(c.height);
  w.Put(c.width);
  w.Put(static_cast<std::int32_t>(c.poses.size()));
  for (const Vec2i& p : c.poses) {
    w.Put(static_cast<std::int32_t>(p.x));
    w.Put(static_cast<std::int32_t>(p.y));
  }
  for (const Tree t : c.cells) w.Put(static_cast<std::uint8_t>(t));
  w.Put(Fnv1a64(w.bytes()));
  return std::move(w.bytes());
}

WorldCheckpoint DeserializeCheckpoint(std::span<const std::uint8_t> bytes) {
  FIREFLEET_THROW_UNLESS(bytes.size() >= 12 + sizeof(std::uint64_t),
                         "checkpoint too short (", bytes.size(), " bytes)");
  FIREFLEET_THROW_UNLESS(std::memcmp(bytes.data(), kMagic, 4) == 0,
                         "not a firefleet world checkpoint (bad magic)");
  std::uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + bytes.size() - sizeof(stored), sizeof(stored));
  FIREFLEET_THROW_UNLESS(Fnv1a64(bytes.first(bytes.size() - sizeof(stored))) == stored,
                         "checkpoint checksum mismatch (file corrupted)");
  ByteReader r(bytes.first(bytes.size() - sizeof(stored)), "checkpoint");
  for (int i = 0; i < 4; ++i) r.Get<char>("magic");
  const auto version = r.Get<std::uint32_t>("version");
  FIREFLEET_THROW_UNLESS(version == kVersion, "checkpoint version ", version,
                         " not supported (this build reads version ", kVersion, ")");
  WorldCheckpoint c;
  c.episode = r.Get<std::uint32_t>("episode");
  c.seed = r.Get<std::uint64_t>("seed");
  c.tau = r.Get<std::int64_t>("tau");
  c.t = r.Get<std::int32_t>("t");
  c.drops = r.Get<std::int64_t>("drops");
  for (auto& s : c.rng) s = r.Get<std::uint64_t>("rng state");
  c.height = r.Get<std::int32_t>("height");
  c.width = r.Get<std::int32_t>("width");
  const auto agents = r.Get<std::int32_t>("agent count");
  FIREFLEET_THROW_UNLESS(c.tau >= 0 && c.t >= 0, "checkpoint has a negative clock");
  FIREFLEET_THROW_UNLESS(c.height > 0 && c.width > 0 &&
                             static_cast<std::int64_t>(c.height) * c.width <= kMaxCells,
                         "checkpoint lattice size ", c.height, " x ", c.width, " out of range");
  FIREFLEET_THROW_UNLESS(agents >= 0 && agents <= kMaxAgents, "checkpoint agent count ", agents,
                         " out of range");
  c.poses.resize(agents);
  for (Vec2i& p : c.poses) {
    p.x = r.Get<std::int32_t>("pose");
    p.y = r.Get<std::int32_t>("pose");
  }
  c.cells.resize(static_cast<size_t>(c.height) * c.width);
  for (Tree& t : c.cells) {
    const auto code = r.Get<std::uint8_t>("cells");
    FIREFLEET_THROW_UNLESS(code <= 2, "checkpoint has a bad cell code ", int{code});
    t = static_cast<Tree>(code);
  }
  FIREFLEET_THROW_UNLESS(r.pos() == bytes.size() - sizeof(stored), "checkpoint has ",
                         bytes.size() - sizeof(stored) - r.pos(), " trailing bytes");
  return c;
}

void SaveCheckpointFile(const std::string& path, const WorldCheckpoint& checkpoint) {
  const std::vector<std::uint8_t> bytes = SerializeCheckpoint(checkpoint);
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  FIREFLEET_THROW_UNLESS(fd >= 0, "cannot write checkpoint '", tmp, "': ", std::strerror(errno));
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ::close(fd);
      FIREFLEET_THROW("failed writing checkpoint '", tmp, "': ", std::strerror(errno));
    }
    done += static_cast<size_t>(n);
  }
  ::fsync(fd);
  ::close(fd);
  FIREFLEET_THROW_UNLESS(::rename(tmp.c_str(), path.c_str()) == 0, "cannot rename checkpoint to '",
                         path, "': ", std::strerror(errno));
}

WorldCheckpoint LoadCheckpointFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  FIREFLEET_THROW_UNLESS(in.good(), "cannot open checkpoint '", path, "'");
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  return DeserializeCheckpoint(bytes);
}

}  // namespace firefleet::core
