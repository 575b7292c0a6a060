#include "runtime/core/learning/policy_factory.h"

#include "runtime/core/central_policy.h"
#include "runtime/core/check.h"
#include "runtime/core/learning/madqn_policy.h"
#include "runtime/core/learning/model_file.h"

namespace firefleet::core {

std::unique_ptr<Policy> MakePolicy(const std::string& name, const std::string& model_path) {
  return MakePolicyFactory(name, model_path)();
}

std::unique_ptr<Policy> MakeOnboardPolicy(const std::string& name, const std::string& model_path) {
  std::unique_ptr<Policy> policy = MakePolicy(name, model_path);
  FIREFLEET_THROW_UNLESS(!policy->reads_world(), "--policy ", name,
                         " reads the true world: it runs in-process only (sim, eval, table2), "
                         "not on an agent or a robot");
  return policy;
}

PolicyFactory MakePolicyFactory(const std::string& name, const std::string& model_path) {
  if (name == "heuristic") {
    return [] { return std::make_unique<HeuristicPolicy>(); };
  }
  if (name == "madqn") {
    // Read and check the file once; every copy shares the weights read-only.
    const std::string path = model_path.empty() ? learning::DefaultModelPath() : model_path;
    auto model = std::make_shared<const learning::QModel>(learning::LoadModel(path));
    return [model] { return std::make_unique<learning::MadqnPolicy>(model); };
  }
  if (name == "central") {
    // Full information (the true world, handed in by RunEpisode): in-process runs only.
    return [] { return std::make_unique<CentralPolicy>(); };
  }
  FIREFLEET_THROW("unknown policy '", name, "' (expected heuristic, madqn or central)");
}

}  // namespace firefleet::core
