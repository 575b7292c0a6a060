#!/usr/bin/env bash
# Installs the npm packages that tests use to check firefleet's output with Foxglove's own
# readers (@mcap/core, @foxglove/omgidl-parser, @foxglove/omgidl-serialization, ...), exactly
# as pinned by tests/npm/package-lock.json, into DIR/node_modules (default build/npm) with
# `npm ci`. Does nothing when DIR already holds an install of the same lock file. Run by
# deploy/install-deps.sh (the set-up step); no test runs it, so the suite needs no network.
# With --check: only says (exit 0) whether DIR holds that install, else why not (exit 77, the
# tests' "skipped" code).
# Usage: deploy/npm-checks.sh [--check] [DIR]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
check=false
if [ "${1:-}" = --check ]; then check=true; shift; fi
dest="${1:-$root/build/npm}"
lock="$root/tests/npm/package-lock.json"
if [ -d "$dest/node_modules" ] && cmp -s "$lock" "$dest/package-lock.json"; then
  exit 0
fi
if $check; then
  echo "SKIP: Foxglove's npm readers are not installed in $dest (the set-up step" \
    "deploy/install-deps.sh installs them; FIREFLEET_NPM_DIR=$dest)" >&2
  exit 77
fi
command -v npm >/dev/null || { echo "npm-checks: npm is not installed (deploy/install-deps.sh)" >&2; exit 1; }
mkdir -p "$dest"
cp "$root/tests/npm/package.json" "$lock" "$dest/"
cd "$dest"
npm ci --no-audit --no-fund --loglevel=error >&2
