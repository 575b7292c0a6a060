// Builds a policy by name: "heuristic" or "madqn" (with a model file; empty = shipped default).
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

}  // namespace firefleet::core
