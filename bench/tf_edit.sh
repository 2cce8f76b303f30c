#!/usr/bin/env bash
# Transfer-function edit latency against the brick count: for gen:shell volumes of 64, 128, 256
# and 384 voxels a side (8 to 1728 bricks of 32), the time from an edit (ramp:0.95:1 to
# ramp:0.5:1 and back) to updated skip maps, for min/max occupancy + isotropic map (chebyshev),
# min/max occupancy + octant maps (chebyshev-aniso) and voxel-classified occupancy
# (`brickray bench tf-edit`, regions of 8, median of ROUNDS rounds of two edits after a warm-up);
# then the chart (bench/plot_tf_edit.py).
#   bench/tf_edit.sh BUILD_DIR OUTDIR [ROUNDS=5]
# Writes OUTDIR/tf_edit.csv and OUTDIR/tf_edit.png.
set -eu
build=$(realpath "$1")
out=$(mkdir -p "$2" && realpath "$2")
rounds="${3:-5}"
here=$(cd "$(dirname "$0")" && pwd)
nice -n 10 "$build/tools/brickray" bench tf-edit --volumes gen:shell:64,gen:shell:128,gen:shell:256,gen:shell:384 \
  --tf ramp:0.95:1 --tf-edit ramp:0.5:1 --region 8 --rounds "$rounds" --csv "$out/tf_edit.csv"
/usr/bin/python3 "$here/plot_tf_edit.py" "$out/tf_edit.csv" "$out/tf_edit.png"
echo "# chart: $out/tf_edit.png" >&2
