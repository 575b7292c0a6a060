#!/usr/bin/env bash
# Installs every Debian 12 package that firefleet's build, tests and demo need.
# Then the npm packages the tests check recordings with (deploy/npm-checks.sh), so that after
# this set-up step no test downloads anything: tests/run.sh works offline.
# Idempotent: prints nothing and touches nothing when everything is already present.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

packages=(
  # toolchain
  build-essential cmake pkg-config git
  # DDS: Fast DDS 2.9 (fastrtps), Fast-CDR 1.0, the IDL code generator and the CLI tools
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools libtinyxml2-dev libasio-dev libssl-dev openssl
  # another vendor's DDS (Cyclone DDS 0.10 and its idlc) reads a --ros2-names fleet in the tests
  cyclonedds-dev cyclonedds-tools
  # headless Chromium runs Foxglove Studio 1.48 (npm @foxglove/studio-base) in the viewer test
  chromium
  # numerics, CLI, JSON
  libeigen3-dev libboost-program-options-dev nlohmann-json3-dev
  # pictures and recordings
  libcairo2-dev libpng-dev libsqlite3-dev fonts-dejavu-core
  # MCAP recordings (chunk compression) and the Foxglove WebSocket bridge
  libzstd-dev liblz4-dev libwebsocketpp-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # the Python module (pybind11) and its tests; torch (python3-torch) is optional, for the
  # training example only (tools/python/scripts/train_dqn.py)
  pybind11-dev python3-dev python3-numpy python3-pytest
  # the Robotarium's simulator (rps, kept in ../shared/thirdparty for the tests) needs these
  python3-matplotlib python3-cvxopt
  # PettingZoo (kept in ../shared/thirdparty for the RL conformance tests) imports this
  python3-typing-extensions
  # network namespaces, fault injection, terminal tests
  iproute2 nftables util-linux procps tmux
  # Debian packages (cpack: file finds the ELF files for dpkg-shlibdeps); man pages from --help
  # (help2man); the packaging test traces the installed binaries' file accesses (strace)
  file help2man strace
)
# Node.js and npm run Foxglove's npm readers that check recordings in the tests
# (deploy/npm-checks.sh). A machine that has them already (e.g. from another Node.js
# distribution, whose nodejs package ships npm) keeps them; otherwise Debian's.
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  packages+=(nodejs npm)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "install-deps: missing packages (${missing[*]}); run as root or install them" >&2
    exit 1
  fi
  echo "install-deps: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# The npm readers, pinned by tests/npm/package-lock.json, where the tests look for them
# ($FIREFLEET_NPM_DIR, default build/npm; CMake's FIREFLEET_NPM_DIR). Nothing when installed.
bash "$root/deploy/npm-checks.sh" "${FIREFLEET_NPM_DIR:-$root/build/npm}"
