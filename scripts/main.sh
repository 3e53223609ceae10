#!/usr/bin/env bash
# The main job: set up what is missing, build, and run the built-in default sweep (the
# paper's scene under calibration error), printing its summary table.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
"$ROOT/scripts/setup.sh"
"$ROOT/scripts/build.sh"
mkdir -p "$ROOT/results"
"$ROOT/build/vsrobust" run -o "$ROOT/results/default.h5" --force "$@"
