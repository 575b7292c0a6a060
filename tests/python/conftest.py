"""Shared helpers: the firefleet CLI of this build and a JSON run of it; the third-party test
packages of ../shared/thirdparty."""

import json
import os
import subprocess
import sys

import pytest

BIN = os.environ.get("FIREFLEET_BIN", os.path.join(os.path.dirname(__file__), "../../build/bin"))


def cli(*args):
    """Runs `firefleet ARGS --json -` and returns the JSON document."""
    exe = os.path.join(BIN, "firefleet")
    if not os.path.exists(exe):
        pytest.fail(f"{exe} is missing: build the firefleet target")
    out = subprocess.run([exe, *map(str, args), "--json", "-"], check=True,
                         capture_output=True, text=True)
    return json.loads(out.stdout)


ROOT = os.environ.get("FIREFLEET_SOURCE_ROOT", os.path.join(os.path.dirname(__file__), "../.."))
THIRDPARTY = os.path.abspath(os.path.join(ROOT, "..", "shared", "thirdparty"))


def use_thirdparty(*folders):
    """Puts ../shared/thirdparty/<folder> of the checkout first on sys.path for each folder (the
    unmodified copies of ../shared/thirdparty/README.md), or skips the calling test module,
    saying which folder is missing (a user's plain clone)."""
    for folder in folders:
        path = os.path.join(THIRDPARTY, folder)
        if not os.path.isdir(os.path.join(path, folder)):
            pytest.skip(f"{folder} is not at {path} (../shared/thirdparty of the checkout)",
                        allow_module_level=True)
    for folder in reversed(folders):
        sys.path.insert(0, os.path.join(THIRDPARTY, folder))
