#!/usr/bin/env bash
# The demo: installs what is missing, builds (release), renders the built-in sparse volume
# (a procedural vessel tree, no download) on the GPU path and prints the image's path.
# Extra arguments go to `brickray render` (e.g. --volume gen:shell:384 --orbit 60,30,2).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/setup.sh
brickray_install_packages
brickray_build release >&2
mkdir -p out
exec build/release/tools/brickray render --out out/demo.png "$@"
