// Builds a policy by name: "heuristic", "madqn" (with a model file; empty = shipped default) or
// "central" (the full-information reference, central_policy.h: it reads the true world, so it
// runs only where RunEpisode hands it in, i.e. in-process sim / eval / table2).
#pragma once

#include <memory>
#include <string>

#include "runtime/core/policy.h"

namespace firefleet::core {

// Throws firefleet::Error for an unknown name or a model file that cannot be loaded.
std::unique_ptr<Policy> MakePolicy(const std::string& name, const std::string& model_path = "");

// A factory that makes independent copies (one per thread) of the named policy. The model file
// is read once, here, so a bad file fails before any thread starts.
PolicyFactory MakePolicyFactory(const std::string& name, const std::string& model_path = "");

// MakePolicy for a runtime that cannot show a policy the true world (a uav_agent process, the
// tracked robots): throws firefleet::Error "--policy central reads the true world: ..." for a
// policy that reads_world(), before anything starts.
std::unique_ptr<Policy> MakeOnboardPolicy(const std::string& name,
                                          const std::string& model_path = "");

}  // namespace firefleet::core
