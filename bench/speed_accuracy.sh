#!/usr/bin/env bash
# Speed against accuracy: for each dataset, every skipping method x step (0.25, 0.5, 1, 2 voxels)
# x early-termination threshold (1 = off, 0.99, 0.95), GPU frame time against PSNR to the CPU
# reference renderer at step 0.125 (bench_accuracy), 256x256, 3 interleaved rounds after a
# warm-up; then one chart per dataset with the Pareto front (bench/plot_speed_accuracy.py).
#   bench/speed_accuracy.sh BUILD_DIR OUTDIR [SIZE=256] [ROUNDS=3]
# Datasets: the MRI data-cache/ch2better.nii.gz (scripts/fetch_data.sh) with tf default, and the
# generated sparse gen:shell:256 with tf ramp:0.95:1 (under 2% of regions occupied).
# Writes OUTDIR/DATASET/accuracy.csv, OUTDIR/DATASET/reference.png, OUTDIR/speed_accuracy_DATASET.png.
set -eu
build=$(realpath "$1")
out=$(mkdir -p "$2" && realpath "$2")
size="${3:-256}"
rounds="${4:-3}"
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
mri="$root/data-cache/ch2better.nii.gz"
[ -s "$mri" ] || { echo "speed_accuracy.sh: $mri missing: run scripts/fetch_data.sh" >&2; exit 1; }

run() {  # NAME VOLUME TF
  mkdir -p "$out/$1"
  nice -n 10 "$build/bench/bench_accuracy" "$2" "$3" "$out/$1" --name "$1" --size "$size" --rounds "$rounds"
  /usr/bin/python3 "$here/plot_speed_accuracy.py" "$out/$1/accuracy.csv" "$out/speed_accuracy_$1.png"
}
run mri "$mri" default
run shell256 gen:shell:256 ramp:0.95:1
echo "# charts: $out/speed_accuracy_mri.png $out/speed_accuracy_shell256.png" >&2
