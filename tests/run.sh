#!/usr/bin/env bash
# The whole test suite: install missing packages, configure (Release), build, run ctest.
# Exit status is the verdict. Usage: tests/run.sh [extra ctest args]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash deploy/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j2
cd build
ctest --output-on-failure -j2 --timeout 900 "$@"
