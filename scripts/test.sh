#!/usr/bin/env bash
# Installs what is needed, builds and runs the whole test suite: every test in the dev build, then
# every test but the `slow` ones again under AddressSanitizer + UndefinedBehaviorSanitizer.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --workflow --preset dev
cmake --workflow --preset asan
