#!/usr/bin/env bash
# Speed against accuracy: for each dataset, every skipping method x step (0.25, 0.5, 1, 2 voxels)
# x early-termination threshold (1 = off, 0.99, 0.95), GPU frame time against PSNR to the CPU
# reference renderer at step 0.125 (brickray bench accuracy), 256x256, 3 interleaved rounds after a
# warm-up; then one chart per dataset with the Pareto front (bench/plot_speed_accuracy.py).
#   bench/speed_accuracy.sh BUILD_DIR OUTDIR [SIZE=256] [ROUNDS=3] [DATASETS=mri,ct,shell256,shell2048]
#                           [WORKDIR=/tmp/brickray-bench]
# Datasets (scripts/fetch_data.sh fetches the real ones into data-cache/): mri, ch2better.nii.gz
# with tf default; ct, the stent CT (stent_128x128x256_i16.nhdr) with tf vessels; shell256, the
# generated sparse gen:shell:256 with tf ramp:0.95:1 (3.4% of regions occupied); shell2048,
# gen:shell:2048 (8 GiB dense, bricked once into WORKDIR/shell2048.brk as
# bench/bench_residency.sh does, about 8 minutes here) streamed under a 1 GiB budget with levels
# of detail at LOD bias 1 and 0.25, against the reference read brick by brick from level 0; the
# voxel-classified method needs every voxel resident and is left out there (2 rounds: a frame of
# method none takes seconds).
# Writes OUTDIR/DATASET/accuracy.csv, OUTDIR/DATASET/reference.png, OUTDIR/speed_accuracy_DATASET.png
# (and OUTDIR/speed_accuracy_shell2048.png with both levels of detail).
set -eu
build=$(realpath "$1")
out=$(mkdir -p "$2" && realpath "$2")
size="${3:-256}"
rounds="${4:-3}"
datasets=",${5:-mri,ct,shell256,shell2048},"
work="${6:-/tmp/brickray-bench}"
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
mri="$root/data-cache/ch2better.nii.gz"
ct="$root/data-cache/stent_128x128x256_i16.nhdr"
for f in "$mri" "$ct"; do
  [ -s "$f" ] || { echo "speed_accuracy.sh: $f missing: run scripts/fetch_data.sh" >&2; exit 1; }
done
want() { [[ "$datasets" == *",$1,"* ]]; }

run() {  # NAME VOLUME TF ROUNDS [brickray bench accuracy options]
  local name="$1" volume="$2" tf="$3" n="$4"
  shift 4
  mkdir -p "$out/$name"
  nice -n 10 "$build/tools/brickray" bench accuracy "$volume" --tf "$tf" --out "$out/$name" --name "$name" --size "$size" \
    --rounds "$n" "$@"
  /usr/bin/python3 "$here/plot_speed_accuracy.py" "$out/$name/accuracy.csv" "$out/speed_accuracy_$name.png"
  echo "# chart: $out/speed_accuracy_$name.png" >&2
}
if want mri; then run mri "$mri" default "$rounds"; fi
if want ct; then run ct "$ct" vessels "$rounds"; fi
if want shell256; then run shell256 gen:shell:256 ramp:0.95:1 "$rounds"; fi
if want shell2048; then
  brk="$work/shell2048.brk"
  if [ ! -s "$brk" ]; then
    mkdir -p "$work"
    echo "# bricking gen:shell:2048 into $brk" >&2
    "$build/tools/brickray" brick gen:shell:2048 "$brk" --quiet
  fi
  for bias in 0 -2; do  # levels: voxels of one pixel, and of a quarter
    run "shell2048_lod$bias" "$brk" ramp:0.95:1 $((rounds < 2 ? rounds : 2)) --gpu-budget 1024 \
      --lod-bias "$bias" --methods none,bricks,occupancy,chebyshev,chebyshev-aniso --erts 1,0.99
  done
  # Both levels of detail on one chart: the LOD bias is a speed/accuracy knob too.
  /usr/bin/python3 "$here/plot_speed_accuracy.py" "$out/shell2048_lod0/accuracy.csv" \
    "$out/shell2048_lod-2/accuracy.csv" "$out/speed_accuracy_shell2048.png"
  echo "# chart: $out/speed_accuracy_shell2048.png" >&2
fi
