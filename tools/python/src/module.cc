// firefleet._core: the pybind11 bindings of BatchedWorlds, the model file and the policies.
// The public Python API (ParallelEnv, VecEnv, spaces, save_model...) is written in Python on
// top of this module (tools/python/firefleet/); option names and types are checked there, value
// ranges here (WorldConfig::Validate), and every firefleet::Error becomes a ValueError.
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "runtime/cli/outcome.h"
#include "runtime/cli/world_options.h"
#include "runtime/core/check.h"
#include "runtime/core/learning/features.h"
#include "runtime/core/learning/madqn_policy.h"
#include "runtime/core/learning/model_file.h"
#include "runtime/core/policy.h"
#include "runtime/core/simulator.h"
#include "tools/python/src/batched_worlds.h"
#include "tools/python/src/robots_binding.h"
#include "tools/viz/episode_renderer.h"
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

namespace py = pybind11;

namespace firefleet::python {
namespace {

template <typename T>
using Array = py::array_t<T, py::array::c_style>;

// The table's Python rows (cli::kPython) as firefleet/_options.py reads them: name (the key),
// type (int, real or text), default, unit, help and choices; a pair of rows sharing a key
// (station) is one entry of type "pair".
py::list WorldOptionRows() {
  const cli::CommonOptions defaults;
  py::list rows;
  py::dict pairs;  // key -> the entry of a pair, filled by its second row
  for (const cli::WorldOption& row : cli::WorldOptionTable()) {
    if ((row.needed_by & cli::kPython) == 0) continue;
    const std::string type = std::visit(
        [](auto field) -> std::string {
          using T = std::decay_t<decltype(field(std::declval<cli::CommonOptions&>()))>;
          if constexpr (std::is_same_v<T, std::string>) return "text";
          if constexpr (std::is_same_v<T, double>) return "real";
          return "int";
        },
        row.field);
    const py::object value = py::module_::import("json").attr("loads")(
        cli::OptionJson(row, defaults).dump());
    if (row.pair_index >= 0) {
      if (!pairs.contains(row.key)) {
        py::dict entry;
        entry["name"] = row.key;
        entry["type"] = "pair";
        entry["default"] = py::list();
        entry["unit"] = row.unit;
        entry["help"] = std::string(row.help) + " (and the next)";
        entry["choices"] = py::list();
        pairs[row.key] = entry;
        rows.append(entry);
      }
      pairs[row.key]["default"].cast<py::list>().append(value);
      continue;
    }
    py::dict entry;
    entry["name"] = row.key;
    entry["type"] = type;
    entry["default"] = value;
    entry["unit"] = row.unit;
    entry["help"] = row.help;
    entry["choices"] = row.choices;
    rows.append(entry);
  }
  return rows;
}

// Reads the options dict that firefleet/_options.py has checked (names and types) into
// EnvOptions: the table's Python rows through cli::CommonOptions and FinishWorldOptions (the
// command line's checks and messages), then the forms only Python has (fires and starts as
// lists of cells) and the environment's own keys. Ranges are checked by EnvOptions::Validate.
EnvOptions OptionsFromDict(const py::dict& d) {
  cli::CommonOptions c;
  py::object fire_cells = py::none();
  py::object start_cells = py::none();
  for (const cli::WorldOption& row : cli::WorldOptionTable()) {
    if ((row.needed_by & cli::kPython) == 0) continue;
    py::object v = d[row.key];
    if (row.pair_index >= 0) v = v.cast<py::tuple>()[row.pair_index];
    if (std::string(row.key) == "fires" && !py::isinstance<py::int_>(v)) {
      fire_cells = v;
      continue;
    }
    if (std::string(row.key) == "starts" && !py::isinstance<py::str>(v)) {
      start_cells = v;
      continue;
    }
    const std::string text = py::isinstance<py::str>(v)
                                 ? v.cast<std::string>()
                                 : py::str(py::module_::import("json").attr("dumps")(v))
                                       .cast<std::string>();
    cli::SetOptionText(row, c, text);
  }
  core::WorldConfig& cw = c.world;
  if (!fire_cells.is_none()) {
    for (const auto& cell : fire_cells.cast<std::vector<std::pair<int, int>>>()) {
      cw.initial_fire.push_back({cell.first, cell.second});
    }
    FIREFLEET_THROW_UNLESS(!cw.initial_fire.empty(), "fires: the list of burning cells is empty");
    for (const core::Cell& cell : cw.initial_fire) {
      FIREFLEET_THROW_UNLESS(cell.row >= 0 && cell.row < cw.forest.height && cell.col >= 0 &&
                                 cell.col < cw.forest.height,
                             "fires: cell (", cell.row, ", ", cell.col, ") is outside the ",
                             cw.forest.height, " x ", cw.forest.height, " forest");
    }
  }
  if (!start_cells.is_none()) {
    for (const auto& p : start_cells.cast<std::vector<std::pair<int, int>>>()) {
      cw.starts.push_back({p.first, p.second});
    }
  }
  cw.t_max = d["t_max"].cast<int>();
  const auto camera = d["camera"].cast<std::pair<int, int>>();
  cw.camera_h = camera.first;
  cw.camera_w = camera.second;
  cli::FinishWorldOptions(c);
  EnvOptions o;
  o.world = c.world;
  o.layout = learning::ParseFeatureLayout(d["features"].cast<std::string>());
  const auto approach = d["approach"].cast<std::string>();
  if (approach == "rule") {
    o.approach = Approach::kRule;
  } else if (approach == "actions") {
    o.approach = Approach::kActions;
  } else {
    FIREFLEET_THROW("unknown approach '", approach, "' (expected rule or actions)");
  }
  o.interval_memory = d["interval_memory"].cast<bool>();
  o.Validate();
  return o;
}

// The result as `firefleet sim` writes it (cli::ToJson, one list of fields) plus the outcome.
py::dict ResultDict(const core::EpisodeResult& r) {
  nlohmann::json j = cli::ToJson(r);
  j["outcome"] = cli::OutcomeName(r.f);
  return py::module_::import("json").attr("loads")(j.dump());
}

using ModelPtr = std::shared_ptr<learning::QModel>;

// Builds a QModel from per-layer weights W_l (n_{l+1} x n_l, the torch.nn.Linear layout) and
// biases b_l (n_{l+1}).
ModelPtr MakeModel(const std::vector<Array<float>>& weights,
                   const std::vector<Array<float>>& biases, const std::string& layout,
                   const std::string& action_rule, std::pair<int, int> camera,
                   const std::string& notes) {
  FIREFLEET_THROW_UNLESS(!weights.empty(), "save_model: no layers");
  FIREFLEET_THROW_UNLESS(weights.size() == biases.size(), "save_model: ", weights.size(),
                         " weight matrices but ", biases.size(), " bias vectors");
  std::vector<int> sizes;
  for (size_t l = 0; l < weights.size(); ++l) {
    const Array<float>& w = weights[l];
    FIREFLEET_THROW_UNLESS(w.ndim() == 2, "save_model: weight ", l, " has ", w.ndim(),
                           " dimensions, expected 2 (outputs x inputs)");
    const auto out = static_cast<int>(w.shape(0));
    const auto in = static_cast<int>(w.shape(1));
    if (l == 0) sizes.push_back(in);
    FIREFLEET_THROW_UNLESS(in == sizes.back(), "save_model: weight ", l, " has ", in,
                           " inputs, the layer before has ", sizes.back(), " outputs");
    FIREFLEET_THROW_UNLESS(biases[l].ndim() == 1 && biases[l].shape(0) == out, "save_model: bias ",
                           l, " must have shape (", out, ",)");
    sizes.push_back(out);
  }
  auto model = std::make_shared<learning::QModel>(learning::QModel{
      .layout = learning::ParseFeatureLayout(layout),
      .camera_h = camera.first,
      .camera_w = camera.second,
      .net = learning::Mlp(sizes),
      .action_rule = learning::ParseActionRule(action_rule),
      .notes = notes,
  });
  const int want = learning::FeatureSize(model->layout, camera.first, camera.second);
  FIREFLEET_THROW_UNLESS(sizes.front() == want, "save_model: the first layer has ", sizes.front(),
                         " inputs; layout '", layout, "' with a ", camera.first, " x ",
                         camera.second, " camera has ", want, " features");
  FIREFLEET_THROW_UNLESS(sizes.back() == core::kNumMoves, "save_model: the last layer has ",
                         sizes.back(), " outputs, expected 9 Q-values");
  for (size_t l = 0; l < weights.size(); ++l) {
    const auto li = static_cast<int>(l);
    // numpy's row-major (out x in) into Eigen's column-major view.
    model->net.weight(li) =
        Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
            weights[l].data(), sizes[l + 1], sizes[l]);
    model->net.bias(li) = Eigen::Map<const learning::VectorXf>(biases[l].data(), sizes[l + 1]);
  }
  for (const float v : model->net.params()) {
    FIREFLEET_THROW_UNLESS(std::isfinite(v), "save_model: a weight is not finite (", v, ")");
  }
  return model;
}

// Q-values of the features (batch x F) through the model's network: batch x 9.
Array<float> QValues(const learning::QModel& model, const Array<float>& features) {
  const int f = model.net.input_size();
  FIREFLEET_THROW_UNLESS(features.ndim() == 2 && features.shape(1) == f,
                         "q_values: features must have shape (batch, ", f, ")");
  const auto batch = static_cast<int>(features.shape(0));
  Array<float> out({batch, core::kNumMoves});
  if (batch == 0) return out;
  const float* in = features.data();
  float* q = out.mutable_data();
  {
    py::gil_scoped_release release;
    learning::MlpWorkspace ws(model.net, batch);
    ws.input(batch) = Eigen::Map<const learning::MatrixXf>(in, f, batch);
    model.net.Forward(batch, ws);
    Eigen::Map<learning::MatrixXf>(q, core::kNumMoves, batch) = std::as_const(ws).output(batch);
  }
  return out;
}

py::tuple Step(BatchedWorlds& w, const Array<std::int64_t>& actions, bool final_obs) {
  const auto n = w.num_envs();
  const auto c = w.num_agents();
  const auto f = w.feature_size();
  Array<float> obs({n, c, f});
  Array<float> rewards({n, c});
  py::array_t<bool> terminated(n);
  py::array_t<bool> truncated(n);
  py::object final = py::none();
  StepBuffers out{.obs = obs.mutable_data(),
                  .rewards = rewards.mutable_data(),
                  .terminated = reinterpret_cast<std::uint8_t*>(terminated.mutable_data()),
                  .truncated = reinterpret_cast<std::uint8_t*>(truncated.mutable_data())};
  if (final_obs) {
    Array<float> fo({n, c, f});
    std::memset(fo.mutable_data(), 0, sizeof(float) * n * c * f);
    out.final_obs = fo.mutable_data();
    final = fo;
  }
  const std::span<const std::int64_t> a(actions.data(), static_cast<size_t>(actions.size()));
  {
    py::gil_scoped_release release;
    w.Step(a, out);
  }
  return py::make_tuple(obs, rewards, terminated, truncated, final);
}

// ParallelEnv's per-agent dicts, built here because at 10 agents the Python version of this
// loop cost more than the step itself (docs/perf.md). Keys are interned once.
struct InfoKeys {
  py::str f{"f"}, outcome{"outcome"}, tank{"tank"}, memory{"memory"};
  py::str running{"running"};
};

const InfoKeys& Keys() {
  static const InfoKeys* keys = new InfoKeys();  // never destroyed: outlives the interpreter
  return *keys;
}

// infos of world 0: {agent: {"f", "outcome", "tank", "memory"} plus, once the episode ended,
// the result fields (forest_digest, t_final, tau_final, truncated, ...)}.
py::dict ParallelInfos(const BatchedWorlds& w, const py::list& names, bool ended) {
  const InfoKeys& keys = Keys();
  const int agents = w.num_agents();
  double f = 0.0;
  w.HealthyFractions(&f);
  std::vector<std::int32_t> tanks(agents);
  std::vector<std::uint8_t> memories(agents);
  w.Tanks(tanks.data());
  w.Memories(memories.data());
  py::dict result;
  py::object outcome = keys.running;
  if (ended) {
    result = ResultDict(w.result(0));
    outcome = result["outcome"];
  }
  const py::float_ f_value(f);
  py::dict infos;
  for (int k = 0; k < agents; ++k) {
    py::dict info;
    info[keys.f] = f_value;
    info[keys.outcome] = outcome;
    info[keys.tank] = py::int_(tanks[k]);
    info[keys.memory] = py::bool_(memories[k] != 0);
    if (ended) {
      for (const auto& item : result) {
        if (!info.contains(item.first)) info[item.first] = item.second;
      }
    }
    infos[names[k]] = info;
  }
  return infos;
}

// A move from a ParallelEnv action value: a Python or numpy integer 0..8 (not a bool).
std::int64_t ParallelAction(PyObject* v, const py::handle& name) {
  const char* type = Py_TYPE(v)->tp_name;
  const bool integer =
      PyIndex_Check(v) && !PyBool_Check(v) && std::strcmp(type, "numpy.bool_") != 0;
  Py_ssize_t a = -1;
  if (integer) {
    a = PyNumber_AsSsize_t(v, nullptr);
    if (a == -1 && PyErr_Occurred()) PyErr_Clear();
  }
  if (!integer || a < 0 || a >= core::kNumMoves) {
    FIREFLEET_THROW("action for '", py::str(name).cast<std::string>(),
                    "' must be a move 0..8, got ", py::repr(py::handle(v)).cast<std::string>());
  }
  return a;
}

// ParallelEnv.step for world 0: actions = {agent: move} for every name in `names` (the live
// agents, all of them); returns (observations, rewards, terminations, truncations, infos).
py::tuple ParallelStep(BatchedWorlds& w, const py::dict& actions, const py::list& names) {
  const int agents = w.num_agents();
  std::vector<std::int64_t> a(agents);
  for (int k = 0; k < agents; ++k) {
    PyObject* v = PyDict_GetItemWithError(actions.ptr(), names[k].ptr());
    if (v == nullptr) {
      if (PyErr_Occurred()) throw py::error_already_set();
      FIREFLEET_THROW("no action for agent '", py::str(names[k]).cast<std::string>(), "'");
    }
    a[k] = ParallelAction(v, names[k]);
  }
  if (static_cast<int>(py::len(actions)) != agents) {
    const py::set known(names);
    std::string unknown;
    for (const auto& item : actions) {
      if (known.contains(item.first)) continue;
      unknown += (unknown.empty() ? "" : ", ") + py::str(item.first).cast<std::string>();
    }
    FIREFLEET_THROW("actions for unknown agents: ", unknown);
  }
  const int f = w.feature_size();
  Array<float> obs({agents, f});
  std::vector<float> rewards(agents);
  std::uint8_t terminated = 0;
  std::uint8_t truncated = 0;
  const StepBuffers out{.obs = obs.mutable_data(),
                        .rewards = rewards.data(),
                        .terminated = &terminated,
                        .truncated = &truncated};
  {
    py::gil_scoped_release release;
    w.Step(a, out);
  }
  py::dict observations;
  py::dict reward_dict;
  py::dict terminations;
  py::dict truncations;
  const py::bool_ term(terminated != 0);
  const py::bool_ trunc(truncated != 0);
  for (int k = 0; k < agents; ++k) {
    const py::handle name = names[k];
    observations[name] = py::array_t<float>({f}, {sizeof(float)}, obs.data() + k * f, obs);
    reward_dict[name] = py::float_(rewards[k]);
    terminations[name] = term;
    truncations[name] = trunc;
  }
  return py::make_tuple(observations, reward_dict, terminations, truncations,
                        ParallelInfos(w, names, terminated || truncated));
}
Autoreset ParseAutoreset(const std::string& mode) {
  if (mode == "next_step") return Autoreset::kNextStep;
  if (mode == "same_step") return Autoreset::kSameStep;
  if (mode == "disabled") return Autoreset::kDisabled;
  FIREFLEET_THROW("unknown autoreset mode '", mode,
                  "' (expected next_step, same_step or disabled)");
}

// World i's episode so far drawn as `firefleet render --png` draws a whole episode (the same
// view of the same trace, tools/viz/episode_renderer.h): H x W x 3 uint8.
Array<std::uint8_t> RenderRgb(const BatchedWorlds& w, int i, const std::string& title,
                              int cell_px) {
  FIREFLEET_THROW_UNLESS(i >= 0 && i < w.num_envs(), "no environment ", i);
  FIREFLEET_THROW_UNLESS(w.record_traces() && !w.trace(i).frames.empty(), "environment ", i,
                         " keeps no trace (render_mode='rgb_array' does)");
  FIREFLEET_THROW_UNLESS(cell_px >= 2 && cell_px <= 64, "cell_px must be 2..64, got ", cell_px);
  viz::RgbImage image;
  {
    py::gil_scoped_release release;
    viz::EpisodeView view = viz::ViewOfTrace(w.trace(i), w.options().world.u_limit);
    viz::ShowWorld(w.options().world, view);
    view.title = title;
    viz::RenderOptions options;
    options.cell_px = cell_px;
    image = viz::DrawRgb(view, options);
  }
  Array<std::uint8_t> out({image.height, image.width, 3});
  std::memcpy(out.mutable_data(), image.pixels.data(), image.pixels.size());
  return out;
}
}  // namespace
}  // namespace firefleet::python

PYBIND11_MODULE(_core, m) {
  using namespace firefleet;
  using namespace firefleet::python;
  m.doc() = "firefleet's C++ core (the public API is the firefleet package)";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const firefleet::Error& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  m.attr("__version__") = FIREFLEET_VERSION;
  BindRobots(m, &ResultDict);
  py::list moves;
  for (int i = 0; i < core::kNumMoves; ++i) {
    moves.append(std::string(core::MoveName(static_cast<core::Move>(i))));
  }
  m.attr("MOVES") = py::tuple(moves);
  m.def("default_model_path", &learning::DefaultModelPath,
        "Path of the shipped MADQN model (models/madqn_default.ffm in the source tree).");
  m.def(
      "feature_size",
      [](const std::string& layout, int h, int w) {
        return learning::FeatureSize(learning::ParseFeatureLayout(layout), h, w);
      },
      py::arg("layout"), py::arg("camera_h") = 3, py::arg("camera_w") = 3);
  m.def(
      "settings_title",
      [](const std::string& policy, int agents, std::uint64_t seed, int forest, int fires) {
        return viz::SettingsTitle(policy, agents, "seed " + std::to_string(seed), forest, forest,
                                  fires);
      },
      py::arg("policy"), py::arg("agents"), py::arg("seed"), py::arg("forest"), py::arg("fires"),
      "The header title `firefleet render --policy P --seed S` draws for these settings.");
  m.def("world_options", &WorldOptionRows,
        "The world options of the C++ table (runtime/cli/world_option_table.h) that an "
        "environment takes: a list of dicts with name, type, default, unit, help and choices.");
  m.def(
      "check_options", [](const py::dict& d) { OptionsFromDict(d); },
      "Raises ValueError when the checked options dict describes no valid world.");

  py::class_<learning::QModel, ModelPtr>(m, "Model")
      .def_property_readonly(
          "layout", [](const learning::QModel& q) { return learning::FeatureLayoutName(q.layout); })
      .def_property_readonly(
          "camera",
          [](const learning::QModel& q) { return std::make_pair(q.camera_h, q.camera_w); })
      .def_property_readonly("sizes", [](const learning::QModel& q) { return q.net.sizes(); })
      .def_property_readonly(
          "action_rule",
          [](const learning::QModel& q) { return learning::ActionRuleName(q.action_rule); })
      .def_property_readonly("notes", [](const learning::QModel& q) { return q.notes; })
      .def_property_readonly(
          "needs_interval_memory",
          [](const ModelPtr& q) { return learning::MadqnPolicy(q).needs_interval_memory(); })
      .def("weights",
           [](const learning::QModel& q) {
             py::list weights;
             py::list biases;
             for (int l = 0; l < q.net.num_layers(); ++l) {
               const auto rows = q.net.sizes()[l + 1];
               const auto cols = q.net.sizes()[l];
               Array<float> w({rows, cols});
               Eigen::Map<Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
                   w.mutable_data(), rows, cols) = q.net.weight(l);
               Array<float> b(rows);
               Eigen::Map<learning::VectorXf>(b.mutable_data(), rows) = q.net.bias(l);
               weights.append(w);
               biases.append(b);
             }
             return py::make_tuple(weights, biases);
           })
      .def("q_values", &QValues, py::arg("features"));
  m.def("load_model", [](const std::string& path) -> ModelPtr {
    return std::make_shared<learning::QModel>(learning::LoadModel(path));
  });
  m.def("make_model", &MakeModel, py::arg("weights"), py::arg("biases"), py::arg("layout"),
        py::arg("action_rule"), py::arg("camera"), py::arg("notes"));
  m.def("save_model",
        [](const std::string& path, const ModelPtr& model) { learning::SaveModel(path, *model); });
  m.def(
      "run_episode",
      [](const py::dict& options, std::uint64_t seed, const py::object& policy) {
        const EnvOptions o = OptionsFromDict(options);
        std::unique_ptr<core::Policy> p;
        if (py::isinstance<py::str>(policy)) {
          FIREFLEET_THROW_UNLESS(policy.cast<std::string>() == "heuristic", "unknown policy '",
                                 policy.cast<std::string>(), "' (expected heuristic or a Model)");
          p = std::make_unique<core::HeuristicPolicy>();
        } else {
          p = std::make_unique<learning::MadqnPolicy>(policy.cast<ModelPtr>());
        }
        core::EpisodeResult r;
        {
          py::gil_scoped_release release;
          r = core::RunEpisode(o.world, seed, p.get());
        }
        return ResultDict(r);
      },
      py::arg("options"), py::arg("seed"), py::arg("policy") = "heuristic",
      "One episode through core::RunEpisode (what `firefleet sim` runs); returns its result.");

  py::class_<BatchedWorlds>(m, "BatchedWorlds")
      .def(py::init([](const py::dict& options, int num_envs, int threads,
                       const std::string& autoreset, std::uint64_t seed_stride) {
             return std::make_unique<BatchedWorlds>(OptionsFromDict(options), num_envs, threads,
                                                    ParseAutoreset(autoreset), seed_stride);
           }),
           py::arg("options"), py::arg("num_envs"), py::arg("threads"), py::arg("autoreset"),
           py::arg("seed_stride"))
      .def_property_readonly("num_envs", &BatchedWorlds::num_envs)
      .def_property_readonly("num_agents", &BatchedWorlds::num_agents)
      .def_property_readonly("feature_size", &BatchedWorlds::feature_size)
      .def_property_readonly("threads", &BatchedWorlds::threads)
      .def("reset",
           [](BatchedWorlds& w, const Array<std::uint64_t>& seeds) {
             Array<float> obs({w.num_envs(), w.num_agents(), w.feature_size()});
             const std::span<const std::uint64_t> s(seeds.data(), seeds.size());
             float* out = obs.mutable_data();
             {
               py::gil_scoped_release release;
               w.Reset(s, out);
             }
             return obs;
           })
      .def("step", &Step, py::arg("actions"), py::arg("final_obs"))
      .def("parallel_step", &ParallelStep, py::arg("actions"), py::arg("names"))
      .def("parallel_infos", &ParallelInfos, py::arg("names"), py::arg("ended"))
      .def("heuristic_actions",
           [](BatchedWorlds& w) {
             Array<std::int64_t> out({w.num_envs(), w.num_agents()});
             std::int64_t* p = out.mutable_data();
             py::gil_scoped_release release;
             w.HeuristicActions(p);
             return out;
           })
      .def("policy_actions",
           [](BatchedWorlds& w, const ModelPtr& model) {
             Array<std::int64_t> out({w.num_envs(), w.num_agents()});
             std::int64_t* p = out.mutable_data();
             py::gil_scoped_release release;
             w.PolicyActions(model, p);
             return out;
           })
      .def("healthy_fractions",
           [](const BatchedWorlds& w) {
             Array<double> out(w.num_envs());
             w.HealthyFractions(out.mutable_data());
             return out;
           })
      .def("tanks",
           [](const BatchedWorlds& w) {
             Array<std::int32_t> out({w.num_envs(), w.num_agents()});
             w.Tanks(out.mutable_data());
             return out;
           })
      .def("memories",
           [](const BatchedWorlds& w) {
             py::array_t<bool> out({w.num_envs(), w.num_agents()});
             w.Memories(reinterpret_cast<std::uint8_t*>(out.mutable_data()));
             return out;
           })
      .def("positions",
           [](const BatchedWorlds& w) {
             Array<std::int32_t> out({w.num_envs(), w.num_agents(), 2});
             w.Positions(out.mutable_data());
             return out;
           })
      .def("lattice",
           [](const BatchedWorlds& w, int i) {
             FIREFLEET_THROW_UNLESS(i >= 0 && i < w.num_envs(), "no environment ", i);
             const core::Forest& f = w.world(i).forest();
             Array<std::uint8_t> out({f.height(), f.width()});
             w.Lattice(i, out.mutable_data());
             return out;
           })
      .def("clock", [](const BatchedWorlds& w,
                       int i) { return py::make_tuple(w.world(i).t(), w.world(i).tau()); })
      .def("set_record_traces", &BatchedWorlds::set_record_traces, py::arg("on"),
           "Keep each world's episode trace from its next episode on (for render_rgb).")
      .def("render_rgb", &RenderRgb, py::arg("i"), py::arg("title"), py::arg("cell_px") = 10,
           "World i's episode so far as `firefleet render --png` draws it: H x W x 3 uint8.")
      .def("seed", &BatchedWorlds::seed)
      .def("episodes", &BatchedWorlds::episodes)
      .def("ended_in_last_step", &BatchedWorlds::ended_in_last_step)
      .def("result", [](const BatchedWorlds& w, int i) -> py::object {
        if (i < 0 || i >= w.num_envs() || !w.has_result(i)) return py::none();
        return ResultDict(w.result(i));
      });
}
