"""What the Robotarium tests share: where the unmodified rps copy is (../shared/thirdparty beside
the checkout; the importing test module skips, saying why, without it or its packages), the
hardware configuration, and a judge that runs rps's own validity check on poses and velocities
the test sets."""

import os
import sys

import pytest

ROOT = os.environ.get("FIREFLEET_SOURCE_ROOT", os.path.join(os.path.dirname(__file__), "../.."))
RPS = os.path.abspath(os.path.join(ROOT, "..", "shared", "thirdparty", "robotarium_python_simulator"))
if not os.path.isdir(os.path.join(RPS, "rps")):
    pytest.skip(f"the Robotarium simulator is not at {RPS} (../shared/thirdparty of the checkout)",
                allow_module_level=True)
for _needed in ("matplotlib", "cvxopt"):
    try:
        __import__(_needed)
    except ImportError:
        pytest.skip(f"rps needs {_needed} (apt-get install python3-{_needed})",
                    allow_module_level=True)
sys.path.insert(0, RPS)
os.environ.setdefault("MPLBACKEND", "Agg")
from rps.robotarium_abc import ARobotarium  # noqa: E402

HARDWARE = ["--agents", "4", "--forest", "10", "--fires", "2", "--u-limit", "2", "--starts", "uniform",
            "--bounds", "rim"]
ROBOTARIUM_MODEL = os.path.join(ROOT, "models", "madqn_robotarium.ffm")


class Judge(ARobotarium):
    """rps's validity check (_validate) on poses and velocities the test sets; nothing else of
    the simulator runs."""

    def __init__(self, number_of_robots):
        super().__init__(number_of_robots=number_of_robots)
        self.initializing = False

    def get_poses(self):
        return self._poses

    def initialize(self, initial_conditions):
        pass

    def step(self):
        pass

    def debug(self):
        pass
