#include "runtime/core/learning/policy_factory.h"

#include "runtime/core/check.h"

namespace firefleet::core {

std::unique_ptr<Policy> MakePolicy(const std::string& name, const std::string& model_path) {
  return MakePolicyFactory(name, model_path)();
}

PolicyFactory MakePolicyFactory(const std::string& name, const std::string& model_path) {
  (void)model_path;
  if (name == "heuristic") {
    return [] { return std::make_unique<HeuristicPolicy>(); };
  }
  FIREFLEET_THROW_UNLESS(false, "unknown policy '", name, "' (expected heuristic or madqn)");
  return {};
}

}  // namespace firefleet::core
