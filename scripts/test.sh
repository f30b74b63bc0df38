#!/usr/bin/env bash
# Installs what is needed, builds and runs the whole test suite (docs/testing.md): every test in the
# dev build; every test but the `slow` ones and the CLI's argument sweeps again under
# AddressSanitizer + UndefinedBehaviorSanitizer; the concurrent code's tests under ThreadSanitizer;
# and each fuzz target for 10 s. The browser tests (label e2e) drive Debian's Chromium against the
# built web client.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --test
bash scripts/build_web.sh
cmake --workflow --preset dev
cmake --workflow --preset asan
cmake --workflow --preset tsan
bash scripts/fuzz.sh --seconds 10
