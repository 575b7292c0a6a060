// firefleet._core.TrackedFleet (robots_binding.cc): the tracked episode over robots whose poses
// a Python driver supplies (the Robotarium's simulator, firefleet.robotarium).
#pragma once

#include "runtime/core/simulator.h"
#include <pybind11/pybind11.h>

namespace firefleet::python {

namespace py = pybind11;

// Adds TrackedFleet to `m`; `result_dict` turns an episode result into the dict of `firefleet
// sim`'s fields (the module's one conversion).
void BindRobots(py::module_& m, py::dict (*result_dict)(const core::EpisodeResult&));

}  // namespace firefleet::python
