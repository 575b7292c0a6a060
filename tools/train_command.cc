// firefleet train: MADQN training (SPEC §3). `--algo madqn-paper` is the faithful configuration;
// `--algo madqn-plus` (the default) is the learner that produced models/madqn_default.ffm.
// Options given explicitly override the chosen algorithm's defaults.
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "runtime/core/check.h"
#include "runtime/core/learning/dqn_trainer.h"
#include "runtime/core/learning/model_file.h"
#include "tools/commands.h"
#include "tools/world_options.h"

namespace firefleet::tools {
namespace {

// A comma-separated list of numbers (std::stoi or std::stod), one clear error per bad item.
template <typename T>
std::vector<T> ParseList(const std::string& text, const char* option) {
  std::vector<T> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      size_t used = 0;
      if constexpr (std::is_same_v<T, int>) {
        out.push_back(std::stoi(item, &used));
      } else {
        out.push_back(std::stod(item, &used));
      }
      FIREFLEET_THROW_UNLESS(used == item.size(), "--", option, ": bad number '", item, "'");
    } catch (const std::logic_error&) {
      FIREFLEET_THROW("--", option, ": bad number '", item, "'");
    }
  }
  FIREFLEET_THROW_UNLESS(!out.empty(), "--", option, " needs a comma-separated list, got '", text,
                         "'");
  return out;
}

std::vector<int> ParseIntList(const std::string& text, const char* option) {
  return ParseList<int>(text, option);
}

std::vector<double> ParseDoubleList(const std::string& text, const char* option) {
  return ParseList<double>(text, option);
}

}  // namespace

int RunTrain(int argc, char** argv) {
  std::string algo = "madqn-plus";
  std::string out;
  std::string json;
  std::string checkpoint;
  // Every 50 episodes: a checkpoint of the shipped recipe is about 300 MB (the running runs'
  // replay buffers), and writing, copying and hashing it every 10 episodes was a large share of
  // the training's CPU (docs/perf.md). The model does not depend on it.
  int checkpoint_every = 50;
  bool resume = false;
  bool quiet = false;
  po::options_description desc("train options");
  // clang-format off
  desc.add_options()
      ("algo", po::value(&algo)->default_value("madqn-plus"),
       "madqn-paper (SPEC §3, faithful) | madqn-plus (firefleet's learner) | madqn-robotarium "
       "(madqn-plus for the hardware configuration: 10 x 10, 4 agents, u_limit 2, uniform "
       "starts)")
      ("out", po::value(&out)->required(), "model file to write (.ffm)")
      ("episodes", po::value<int>(), "training episodes per run")
      ("runs", po::value<int>(), "independent runs with seeds seed, seed+1, ...; best kept")
      ("seed", po::value<long long>(), "training seed")
      ("hidden", po::value<std::string>(), "hidden layer widths, e.g. 256,256")
      ("features", po::value<std::string>(), "feature layout: paper | extended | extended-tank | extended-wind")
      ("action-rule", po::value<std::string>(),
       "greedy move choice of the model (validation, run time): argmax | tank-economy | "
       "beacon-economy | fire-first")
      ("train-action-rule", po::value<std::string>(),
       "greedy move choice in training episodes: argmax | tank-economy | beacon-economy | "
       "fire-first")
      ("team-sizes", po::value<std::string>(), "team sizes drawn per episode, e.g. 10,10,50")
      ("fire-sizes", po::value<std::string>(), "initial F x F fires drawn per episode, e.g. 4,10")
      ("capacities", po::value<std::string>(),
       "tank capacities drawn per episode, 0 = unlimited, e.g. 0,0,10")
      ("limited-refill", po::value<std::string>(),
       "refill of limited-capacity training episodes: station | never | legacy")
      ("wind-speeds", po::value<std::string>(),
       "wind speeds in m/s drawn per training episode, e.g. 0,3,8 (default 0 = calm)")
      ("random-wind-direction", po::value<bool>(),
       "training episodes with wind blow in a direction uniform in [0, 360) (true | false; "
       "default false = 0, towards +x)")
      ("ignitions", po::value<std::string>(),
       "numbers of F x F ignition blocks drawn per training episode, e.g. 1,3 (default 1)")
      ("forest", po::value<int>(), "forest side N of training and validation episodes")
      ("u-limit", po::value<int>(), "agent steps per model update (training and validation)")
      ("starts", po::value<std::string>(),
       "agent starts of training and validation episodes: reference | uniform")
      ("bounds", po::value<std::string>(),
       "where agents of training and validation episodes may go: none | rim | forest")
      ("t-limit", po::value<int>(), "model updates per training episode")
      ("lr", po::value<float>(), "Adam learning rate")
      ("gamma", po::value<float>(), "discount")
      ("batch", po::value<int>(), "minibatch size")
      ("target-sync", po::value<int>(), "updates between target-network copies")
      ("epsilon-updates", po::value<int>(), "updates over which epsilon anneals")
      ("epsilon-end", po::value<double>(), "final P(ask the heuristic)")
      ("random-explore", po::value<double>(),
       "fraction of exploring draws that take a uniformly random move (0 = SPEC: heuristic)")
      ("prefill", po::value<int>(), "heuristic transitions before learning")
      ("replay-capacity", po::value<long long>(), "replay buffer capacity")
      ("loss", po::value<std::string>(), "mse | huber")
      ("double-dqn", po::value<bool>(), "Double DQN targets (true | false)")
      ("n-step", po::value<int>(), "n-step returns")
      ("updates-per-step", po::value<int>(), "gradient updates per agent step")
      ("wasted-drop-penalty", po::value<double>(),
       "training reward for a drop on an already treated tree (0 = SPEC reward)")
      ("limited-wasted-drop-penalty", po::value<double>(),
       "the same, only for agents whose tank is finite")
      ("terminal-on-empty", po::value<bool>(),
       "an agent whose tank ran empty ends its transitions with discount 0 (true | false)")
      ("ignition-penalty", po::value<double>(),
       "training team term: -this x trees ignited at each model update, to every agent that "
       "acted with c = true before it (0 = SPEC reward)")
      ("validate-every", po::value<int>(), "episodes between validations (0 = keep the final net)")
      ("validate-after", po::value<int>(), "first episode that may be validated")
      ("validation-episodes", po::value<int>(), "episodes per validation cell")
      ("final-candidates", po::value<int>(), "best screened networks re-evaluated at the end")
      ("final-validation-episodes", po::value<int>(),
       "episodes per cell of the final re-evaluation (0 = trust the screening)")
      ("selection-margin-cap", po::value<double>(),
       "largest margin above its target one validation cell adds to the selection score")
      ("threads", po::value<int>(),
       "worker threads (default 0 = one per core): the runs train in parallel and the "
       "validation episodes use the threads left; the model does not depend on it")
      ("checkpoint", po::value(&checkpoint), "checkpoint file (default: OUT.ckpt)")
      ("checkpoint-every", po::value(&checkpoint_every)->default_value(checkpoint_every),
       "episodes between checkpoints (0 = none); each is the running runs' whole state, replay "
       "buffers included (about 300 MB for the shipped recipe)")
      ("resume", po::bool_switch(&resume), "continue from the checkpoint if it exists")
      ("quiet", po::bool_switch(&quiet), "no per-episode progress lines")
      ("json", po::value(&json), "write the result as JSON to FILE ('-' = stdout)");
  // clang-format on
  po::variables_map vm;
  if (!ParseCommandLine(argc, argv, desc,
                        "usage: firefleet train [options] --out FILE\n"
                        "Trains the shared MADQN Q-network and writes a model file.",
                        vm)) {
    return 0;
  }
  learning::TrainConfig c;
  if (algo == "madqn-paper") {
    c = learning::TrainConfig::Paper();
  } else if (algo == "madqn-plus") {
    c = learning::TrainConfig::Plus();
  } else if (algo == "madqn-robotarium") {
    c = learning::TrainConfig::Robotarium();
  } else {
    FIREFLEET_THROW("unknown --algo '", algo,
                    "' (expected madqn-paper, madqn-plus or madqn-robotarium)");
  }
  if (vm.count("forest")) c.forest = vm["forest"].as<int>();
  if (vm.count("u-limit")) c.u_limit = vm["u-limit"].as<int>();
  if (vm.count("starts")) {
    const std::string starts = vm["starts"].as<std::string>();
    FIREFLEET_THROW_UNLESS(starts == "reference" || starts == "uniform", "unknown --starts '",
                           starts, "' (training takes reference or uniform)");
    c.start_mode = core::ParseStartMode(starts);
  }
  if (vm.count("bounds")) c.bounds = core::ParseBounds(vm["bounds"].as<std::string>());
  if (vm.count("episodes")) c.episodes = vm["episodes"].as<int>();
  if (vm.count("runs")) c.runs = vm["runs"].as<int>();
  if (vm.count("seed")) {
    const long long s = vm["seed"].as<long long>();
    FIREFLEET_THROW_UNLESS(s >= 0, "--seed must be >= 0, got ", s);
    c.seed = static_cast<std::uint64_t>(s);
  }
  if (vm.count("hidden")) c.hidden = ParseIntList(vm["hidden"].as<std::string>(), "hidden");
  if (vm.count("features")) c.layout = learning::ParseFeatureLayout(vm["features"].as<std::string>());
  if (vm.count("action-rule")) c.action_rule = learning::ParseActionRule(vm["action-rule"].as<std::string>());
  if (vm.count("train-action-rule")) {
    c.train_action_rule = learning::ParseActionRule(vm["train-action-rule"].as<std::string>());
  }
  if (vm.count("team-sizes")) {
    c.team_sizes = ParseIntList(vm["team-sizes"].as<std::string>(), "team-sizes");
  }
  if (vm.count("fire-sizes")) {
    c.fire_sizes = ParseIntList(vm["fire-sizes"].as<std::string>(), "fire-sizes");
  }
  if (vm.count("capacities")) {
    c.capacities = ParseIntList(vm["capacities"].as<std::string>(), "capacities");
  }
  if (vm.count("limited-refill")) {
    c.limited_refill = core::ParseRefillMode(vm["limited-refill"].as<std::string>());
  }
  if (vm.count("wind-speeds")) {
    c.wind_speeds = ParseDoubleList(vm["wind-speeds"].as<std::string>(), "wind-speeds");
  }
  if (vm.count("random-wind-direction")) {
    c.random_wind_direction = vm["random-wind-direction"].as<bool>();
  }
  if (vm.count("ignitions")) c.ignitions = ParseIntList(vm["ignitions"].as<std::string>(), "ignitions");
  if (vm.count("t-limit")) c.t_limit = vm["t-limit"].as<int>();
  if (vm.count("lr")) c.learning_rate = vm["lr"].as<float>();
  if (vm.count("gamma")) c.gamma = vm["gamma"].as<float>();
  if (vm.count("batch")) c.batch = vm["batch"].as<int>();
  if (vm.count("target-sync")) c.target_sync = vm["target-sync"].as<int>();
  if (vm.count("epsilon-updates")) c.epsilon_updates = vm["epsilon-updates"].as<int>();
  if (vm.count("epsilon-end")) c.epsilon_end = vm["epsilon-end"].as<double>();
  if (vm.count("prefill")) c.prefill = vm["prefill"].as<int>();
  if (vm.count("replay-capacity")) c.replay_capacity = vm["replay-capacity"].as<long long>();
  if (vm.count("loss")) {
    const std::string loss = vm["loss"].as<std::string>();
    FIREFLEET_THROW_UNLESS(loss == "mse" || loss == "huber", "unknown --loss '", loss,
                           "' (expected mse or huber)");
    c.huber = loss == "huber";
  }
  if (vm.count("double-dqn")) c.double_dqn = vm["double-dqn"].as<bool>();
  if (vm.count("n-step")) c.n_step = vm["n-step"].as<int>();
  if (vm.count("updates-per-step")) c.updates_per_step = vm["updates-per-step"].as<int>();
  if (vm.count("wasted-drop-penalty")) c.wasted_drop_penalty = vm["wasted-drop-penalty"].as<double>();
  if (vm.count("limited-wasted-drop-penalty")) {
    c.limited_wasted_drop_penalty = vm["limited-wasted-drop-penalty"].as<double>();
  }
  if (vm.count("terminal-on-empty")) c.terminal_on_empty = vm["terminal-on-empty"].as<bool>();
  if (vm.count("random-explore")) c.random_explore = vm["random-explore"].as<double>();
  if (vm.count("ignition-penalty")) c.ignition_penalty = vm["ignition-penalty"].as<double>();
  if (vm.count("validate-every")) c.validate_every = vm["validate-every"].as<int>();
  if (vm.count("validate-after")) c.validate_after = vm["validate-after"].as<int>();
  if (vm.count("validation-episodes")) c.validation_episodes = vm["validation-episodes"].as<int>();
  if (vm.count("final-candidates")) c.final_candidates = vm["final-candidates"].as<int>();
  if (vm.count("final-validation-episodes")) {
    c.final_validation_episodes = vm["final-validation-episodes"].as<int>();
  }
  if (vm.count("selection-margin-cap")) {
    c.selection_margin_cap = vm["selection-margin-cap"].as<double>();
  }
  if (vm.count("threads")) c.threads = vm["threads"].as<int>();
  c.Validate();
  FIREFLEET_THROW_UNLESS(checkpoint_every >= 0, "--checkpoint-every must be >= 0, got ",
                         checkpoint_every);

  learning::TrainHooks hooks;
  hooks.checkpoint_path = checkpoint.empty() ? out + ".ckpt" : checkpoint;
  hooks.checkpoint_every = checkpoint_every;
  hooks.resume = resume;
  if (checkpoint_every == 0) hooks.checkpoint_path.clear();
  if (!quiet) {
    hooks.on_episode = [&c](const learning::EpisodeStats& s) {
      std::fprintf(stderr,
                   "train: run %d/%d episode %d/%d agents %d fires %d reward %.1f loss %.4f "
                   "epsilon %.3f f %.3f updates %lld updates/s %.0f",
                   s.run + 1, c.runs, s.episode, c.episodes, s.agents, s.fires, s.reward,
                   s.mean_loss, s.epsilon, s.f, static_cast<long long>(s.updates),
                   s.updates_per_s);
      if (s.validated) {
        std::fprintf(stderr, " | validation score %+.4f wins", s.validation_score);
        for (const double w : s.validation_wins) std::fprintf(stderr, " %.2f", w);
        if (s.new_best) std::fprintf(stderr, " (best)");
      }
      std::fprintf(stderr, "\n");
    };
  }
  hooks.on_candidate = [](int run, int episode, double screening, double score,
                          const std::vector<double>& wins) {
    std::fprintf(stderr, "train: candidate run %d episode %d screening %+.4f final %+.4f wins", run + 1,
                 episode, screening, score);
    for (const double w : wins) std::fprintf(stderr, " %.3f", w);
    std::fprintf(stderr, "\n");
  };
  std::fprintf(stderr, "train: hyper-parameters\n%s", learning::Describe(c).c_str());

  const learning::TrainResult r = learning::Train(c, hooks);
  learning::SaveModel(out, r.model);

  std::printf("episodes: %d\nupdates: %lld\nwall_s: %.1f\nout: %s\n", r.episodes,
              static_cast<long long>(r.updates), r.wall_s, out.c_str());
  if (r.selected) {
    std::printf("selected: run %d episode %d validation score %+.4f\n", r.best_run + 1,
                r.best_episode, r.best_score);
  }
  nlohmann::json j = {{"episodes", r.episodes},
                      {"updates", r.updates},
                      {"wall_s", r.wall_s},
                      {"out", out},
                      {"algo", c.algo},
                      {"selected", r.selected},
                      {"best_run", r.best_run + 1},  // 1-based, as printed
                      {"best_episode", r.best_episode},
                      {"best_score", r.best_score},
                      {"updates_per_s", r.wall_s > 0 ? r.updates / r.wall_s : 0.0},
                      {"parameters", r.model.net.num_params()}};
  WriteJson(j, json);
  return 0;
}

}  // namespace firefleet::tools
