#!/usr/bin/env bash
# Installs what is needed, builds and runs the whole test suite: every test in the dev build, then
# every test but the `slow` ones again under AddressSanitizer + UndefinedBehaviorSanitizer. The
# browser tests (label e2e) drive Debian's Chromium against the built web client.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --test
bash scripts/build_web.sh
cmake --workflow --preset dev
cmake --workflow --preset asan
