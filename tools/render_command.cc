// firefleet render: an episode as a PNG of its final state and an animated GIF, drawn like the
// paper's Fig. 1 and 6. The episode is run in-process from the common world options (the same
// episode `sim` and `launch` run for those options), or read from a recording (--recording).
// With --arena or --projector, a recording of robots is drawn as the projector view instead: the
// arena in metres as in the paper's Fig. 8 (tools/viz/projector.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "runtime/core/check.h"
#include "runtime/core/learning/policy_factory.h"
#include "runtime/core/robots/arena.h"
#include "tools/commands.h"
#include "tools/viz/dds/recording_view.h"
#include "tools/viz/episode_renderer.h"
#include "tools/viz/projector.h"
#include "tools/world_options.h"

namespace firefleet::tools {
namespace {

// Paths are short unless --trail was given: whole paths of a long episode cover the lattice.
// The PNG shows the last viz::kAutoTrailUpdates model updates, the GIF the last 6 frames.
viz::RenderOptions GifRenderOptions(viz::RenderOptions o, const po::variables_map& vm,
                                    const viz::GifOptions& anim) {
  if (!vm.count("trail")) o.trail_steps = 6 * anim.steps_per_frame;
  return o;
}

// The header's first line: the settings of the run, as a recording of it gives them (so that
// both draw the same picture).
std::string SettingsTitle(const CommonOptions& o) {
  const core::WorldConfig& w = o.world;
  return viz::SettingsTitle(o.policy, w.agents, "seed " + std::to_string(o.seed), w.forest.height,
                            w.forest.width, w.fires);
}

// The projector view of a recording: `arena_file`, or the arena the recorder stored.
int RenderProjector(const std::string& recording, const std::string& arena_file,
                    std::int64_t episode, const std::string& title, const std::string& png,
                    const std::string& gif, double at_s, const viz::ProjectorOptions& options,
                    const viz::ProjectorGifOptions& anim) {
  const viz::RecordingReader reader(recording);
  core::robots::Arena arena;
  if (!arena_file.empty()) {
    arena = core::robots::LoadArenaFile(arena_file);
  } else {
    const std::string ini = reader.Meta("arena_ini");
    FIREFLEET_THROW_UNLESS(!ini.empty(), "recording '", recording,
                           "' stores no arena (record it with --arena, or give --arena FILE)");
    arena = core::robots::ParseArena(ini, recording + " (meta arena_ini)");
  }
  std::int64_t rejected = 0;
  viz::ProjectorView view = viz::ProjectorOfRecording(reader, arena, episode, &rejected);
  arena.Validate(view.side);
  if (!title.empty()) view.title = title;
  int robots = 0;
  std::int64_t poses = 0;
  for (const auto& track : view.robots) {
    robots += !track.empty();
    poses += static_cast<std::int64_t>(track.size());
  }
  std::printf("recording: %s\nrobots: %d\nposes: %lld\nrejected_poses: %lld\nsim_s: %.3f .. %.3f\n",
              recording.c_str(), robots, static_cast<long long>(poses),
              static_cast<long long>(rejected), view.start_s(), view.end_s());
  if (!png.empty()) {
    viz::WriteProjectorPng(view, png, options, at_s);
    std::printf("png: %s\n", png.c_str());
  }
  if (!gif.empty()) {
    const int frames = viz::WriteProjectorGif(view, gif, options, anim);
    std::printf("gif: %s (%d frames)\n", gif.c_str(), frames);
  }
  return 0;
}

}  // namespace

int RunRender(int argc, char** argv) {
  CommonOptions o;
  std::string png, gif, title;
  viz::RenderOptions render;
  viz::GifOptions anim;
  bool no_trajectories = false;
  long long at_tau = -1;
  std::string recording;
  long long episode = -1;
  std::string arena_file;
  bool projector = false;
  viz::ProjectorOptions projector_options;
  viz::ProjectorGifOptions projector_gif;
  double at_s = -1;
  bool no_safety = false;
  po::options_description desc("render options");
  AddWorldOptions(desc, o);
  // clang-format off
  desc.add_options()
      ("png", po::value(&png), "write the final state (or --tau) as PNG to FILE")
      ("gif", po::value(&gif), "write the episode as an animated GIF to FILE")
      ("cell-px", po::value(&render.cell_px)->default_value(10), "pixels per lattice cell")
      ("frame-steps", po::value(&anim.steps_per_frame),
       "agent steps per GIF frame (default: --u-limit, one frame per model update)")
      ("delay-cs", po::value(&anim.delay_cs)->default_value(8), "GIF frame time, 1/100 s")
      ("tau", po::value(&at_tau), "draw the PNG at this agent step instead of the end")
      ("no-trajectories", po::bool_switch(&no_trajectories), "do not draw the agents' paths")
      ("trail", po::value(&render.trail_steps),
       ("draw only the last N agent steps of each path (0 = the whole path; default: the PNG "
        "shows the last " + std::to_string(viz::kAutoTrailUpdates) +
        " model updates, the GIF the last 6 frames)").c_str())
      ("title", po::value(&title), "header text (default: the options of the run)")
      ("recording", po::value(&recording),
       "draw an episode of this recording (firefleet record) instead of running one")
      ("episode", po::value(&episode), "with --recording: the episode number (default: the first)")
      ("arena", po::value(&arena_file),
       "with --recording: draw the projector view (robots in metres, as the paper's Fig. 8) on "
       "this arena INI file")
      ("projector", po::bool_switch(&projector),
       "with --recording: the projector view on the arena stored by `record --arena`")
      ("px-per-m", po::value(&projector_options.px_per_m)->default_value(300.0),
       "projector view: pixels per metre")
      ("frame-s", po::value(&projector_gif.frame_s)->default_value(0.5),
       "projector GIF: simulated seconds per frame (doubled until at most 600 frames)")
      ("trail-s", po::value(&projector_options.trail_s)->default_value(5.0),
       "projector view: draw each robot's path over the last S simulated seconds (0 = none)")
      ("at-s", po::value(&at_s), "projector PNG: the state at this simulated time (default: the end)")
      ("no-safety", po::bool_switch(&no_safety), "projector view: no safety circles");
  // clang-format on
  po::variables_map vm;
  if (!ParseCommandLine(argc, argv, desc,
                        "usage: firefleet render [options] --png FILE --gif FILE\n"
                        "Runs one episode in-process (the world options as for `sim`) and draws "
                        "it: healthy green,\nburning red, burnt black, UAVs as numbered circles "
                        "with their recent paths, the station as a square;\nthe header gives the "
                        "settings, the clock and the outcome, a key and cell coordinates explain "
                        "the rest.\n"
                        "       firefleet render --recording FILE --arena ARENA.ini --png FILE "
                        "--gif FILE\n"
                        "Draws a recorded robot run as the projector view: the forest on the "
                        "arena floor in metres,\nthe robots as oriented discs with ids and "
                        "safety circles, a scale bar, the clock and a key.",
                        vm)) {
    return 0;
  }
  FinishWorldOptions(o);
  FIREFLEET_THROW_UNLESS(!png.empty() || !gif.empty(), "nothing to do: give --png and/or --gif");
  FIREFLEET_THROW_UNLESS(at_tau >= -1, "--tau must be >= 0, got ", at_tau);
  if (!vm.count("frame-steps")) anim.steps_per_frame = o.world.u_limit;
  render.trajectories = !no_trajectories;
  FIREFLEET_THROW_UNLESS(episode >= -1, "--episode must be >= 0, got ", episode);
  FIREFLEET_THROW_UNLESS(!vm.count("trail") || render.trail_steps >= 0, "--trail must be >= 0, got ",
                         render.trail_steps);
  FIREFLEET_THROW_UNLESS(render.cell_px >= 2 && render.cell_px <= 64, "--cell-px must be 2..64, got ",
                         render.cell_px);

  if (!arena_file.empty() || projector) {
    FIREFLEET_THROW_UNLESS(!recording.empty(), "--arena and --projector need --recording FILE");
    FIREFLEET_THROW_UNLESS(!(projector && !arena_file.empty()),
                           "give --arena FILE or --projector, not both");
    FIREFLEET_THROW_UNLESS(at_tau == -1, "--tau is for the lattice picture; use --at-s SECONDS");
    FIREFLEET_THROW_UNLESS(!vm.count("at-s") || (std::isfinite(at_s) && at_s >= 0),
                           "--at-s must be >= 0, got ", at_s);
    projector_options.safety_circles = !no_safety;
    projector_gif.delay_cs = anim.delay_cs;
    return RenderProjector(recording, arena_file, episode, title, png, gif, at_s,
                           projector_options, projector_gif);
  }
  if (!recording.empty()) {
    const viz::RecordingReader reader(recording);
    viz::EpisodeView view = viz::ViewOfRecording(reader, episode);
    if (!title.empty()) view.title = title;
    if (!vm.count("frame-steps") && view.forests.size() >= 2) {
      // One GIF frame per model update, as for an in-process run.
      anim.steps_per_frame = static_cast<int>(
          std::max<std::int64_t>(1, view.forests[1].tau - view.forests[0].tau));
    }
    std::printf("recording: %s\nagents: %d\nt_final: %d\ntau_final: %lld\n", recording.c_str(),
                view.agents(), view.forests.back().t, static_cast<long long>(view.final_tau()));
    if (!png.empty()) {
      viz::WritePng(view, png, render, at_tau);
      std::printf("png: %s\n", png.c_str());
    }
    if (!gif.empty()) {
      const int frames = viz::WriteGif(view, gif, GifRenderOptions(render, vm, anim), anim);
      std::printf("gif: %s (%d frames)\n", gif.c_str(), frames);
    }
    return 0;
  }

  std::unique_ptr<core::Policy> policy;
  if (o.world.agents > 0) policy = core::MakePolicy(o.policy, o.model);
  core::EpisodeTrace trace;
  const core::EpisodeResult r = core::RunEpisode(o.world, static_cast<std::uint64_t>(o.seed),
                                                 policy.get(), &trace);
  viz::EpisodeView view = viz::ViewOfTrace(trace, o.world.u_limit);
  viz::ShowWorld(o.world, view);
  view.title = title.empty() ? SettingsTitle(o) : title;

  std::printf("seed: %llu\nf: %.4f\nt_final: %d\ntau_final: %lld\nforest_digest: %s\n",
              static_cast<unsigned long long>(r.seed), r.f, r.t_final,
              static_cast<long long>(r.tau_final), r.forest_digest.c_str());
  if (!png.empty()) {
    viz::WritePng(view, png, render, at_tau);
    std::printf("png: %s\n", png.c_str());
  }
  if (!gif.empty()) {
    const int frames = viz::WriteGif(view, gif, GifRenderOptions(render, vm, anim), anim);
    std::printf("gif: %s (%d frames)\n", gif.c_str(), frames);
  }
  nlohmann::json j = ToJson(r);
  j["png"] = png;
  j["gif"] = gif;
  j["config"] = WorldToJson(o);
  WriteJson(j, o.json);
  return 0;
}

}  // namespace firefleet::tools
