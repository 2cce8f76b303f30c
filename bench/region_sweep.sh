#!/usr/bin/env bash
# Region size sweep: for each dataset, every skipping method at skip-map regions of 4, 8 and 16
# voxels (bricks of 32): GPU frame time, samples and map reads per ray, skip-map memory and
# rebuild time (`brickray bench regions`, 256x256, step 0.5, orbit 30,20,2.2, median of 5
# interleaved rounds after a warm-up); then one chart per dataset (bench/plot_regions.py).
#   bench/region_sweep.sh BUILD_DIR OUTDIR [SIZE=256] [ROUNDS=5]
# Datasets: the MRI data-cache/ch2better.nii.gz (scripts/fetch_data.sh) with tf default, and the
# generated sparse gen:shell:256 with tf ramp:0.95:1.
# Writes OUTDIR/regions_DATASET.csv and OUTDIR/regions_DATASET.png (DATASET: mri, shell256).
set -eu
build=$(realpath "$1")
out=$(mkdir -p "$2" && realpath "$2")
size="${3:-256}"
rounds="${4:-5}"
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
cd "$root"  # the CSV names the volume as given: data-cache/..., not this checkout's path
mri="data-cache/ch2better.nii.gz"
[ -s "$mri" ] || { echo "region_sweep.sh: $root/$mri missing: run scripts/fetch_data.sh" >&2; exit 1; }

run() {  # NAME VOLUME TF
  nice -n 10 "$build/tools/brickray" bench regions "$2" --tf "$3" --name "$1" --size "$size" \
    --rounds "$rounds" --regions 4,8,16 --csv "$out/regions_$1.csv"
  /usr/bin/python3 "$here/plot_regions.py" "$out/regions_$1.csv" "$out/regions_$1.png"
}
run mri "$mri" default
run shell256 gen:shell:256 ramp:0.95:1
echo "# charts: $out/regions_mri.png $out/regions_shell256.png" >&2
