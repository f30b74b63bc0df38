#!/usr/bin/env bash
# Builds the browser client into web/dist (what `skytopia serve` serves): `npm ci` installs the
# exact versions of web/package-lock.json from the npm registry, then Vite bundles the client.
set -euo pipefail
cd "$(dirname "$0")/../web"
npm ci --no-audit --no-fund --loglevel=error
npm run build --silent
