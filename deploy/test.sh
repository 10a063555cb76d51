#!/usr/bin/env bash
# Installs, builds, runs every test (unit + loopback integration, both DDS vendors).
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/setup.sh
cd build
ctest --output-on-failure -j2 --timeout 600 "$@"
