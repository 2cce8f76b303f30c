#!/usr/bin/env bash
# The peer comparison, on this machine, in one run:
#  1. VTK 9.1 vtkGPUVolumeRayCastMapper (python3-vtk9 under xvfb-run: GLX on llvmpipe) against
#     brickray's GPU ray caster on the same volume, transfer function, camera, image size and
#     sample distance (0.5 voxel), for the MRI (tf default), gen:shell:256 (ramp:0.95:1) and the
#     stent CT (vessels; scripts/fetch_data.sh):
#     frame times (median of 7 after 2 warm-ups, REPEATS alternating runs, median of the
#     medians) and PSNR of both images to brickray's CPU reference at step 0.125.
#  2. OpenVDB's vdb_render (CPU) against brickray on a fog VDB made by vdb_tool: frame time.
#   bench/peer.sh BUILD_DIR OUTDIR [SIZE=256] [REPEATS=3]
# Writes OUTDIR/peer_DATASET/ (images, CSVs, vtk.jsonl), OUTDIR/peer_DATASET.png (side by side),
# OUTDIR/vdb/ and OUTDIR/peer.md (the tables).
set -eu
build=$(realpath "$1")
out=$(mkdir -p "$2" && realpath "$2")
size="${3:-256}"
repeats="${4:-3}"
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
step=0.5
methods=none,chebyshev,chebyshev-aniso
erts=1,0.996  # VTK terminates rays at opacity 1 - 1/255 = 0.996
/usr/bin/python3 -c "import vtk" 2>/dev/null || { echo "peer.sh: apt-get install python3-vtk9 xvfb xauth" >&2; exit 1; }

ours() {  # DIR VOLUME TF CSV [extra...]
  local dir=$1 volume=$2 tf=$3 csv=$4; shift 4
  nice -n 10 "$build/tools/brickray" bench accuracy "$volume" --tf "$tf" --out "$dir" --name "$(basename "$dir")" --size "$size" \
    --rounds 5 --methods "$methods" --steps "$step" --erts "$erts" --csv "$csv" "$@"
}

vtk_peer() {  # NAME VOLUME TF
  local dir="$out/peer_$1"
  mkdir -p "$dir"
  rm -f "$dir"/vtk.jsonl "$dir"/times_*.csv
  ours "$dir" "$2" "$3" accuracy.csv --export --images   # reference, images, export for VTK
  for r in $(seq 1 "$repeats"); do
    ours "$dir" "$2" "$3" "times_$r.csv" --no-reference
    nice -n 10 xvfb-run -a -s "-screen 0 1024x768x24" /usr/bin/python3 "$here/peer_vtk.py" "$dir" --step "$step" \
      --frames 7 | tee -a "$dir/vtk.jsonl"
  done
}

vdb_peer() {
  local dir="$out/vdb"
  mkdir -p "$dir"
  rm -f "$dir"/vdb_render.jsonl "$dir"/times_*.csv
  [ -s "$dir/fog.vdb" ] || nice -n 10 vdb_tool -platonic f=12 s=100 v=0.5 -ls2fog -write "$dir/fog.vdb" >&2
  ours "$dir" "$dir/fog.vdb" default accuracy.csv --export --images
  for r in $(seq 1 "$repeats"); do
    ours "$dir" "$dir/fog.vdb" default "times_$r.csv" --no-reference
    /usr/bin/python3 "$here/peer_vdb_render.py" "$dir" --step "$step" --runs 1
  done
}

vtk_peer mri "$root/data-cache/ch2better.nii.gz" default
vtk_peer shell256 gen:shell:256 ramp:0.95:1
vtk_peer ct "$root/data-cache/stent_128x128x256_i16.nhdr" vessels
vdb_peer
/usr/bin/python3 "$here/compare_peer.py" "$out" | tee "$out/peer.md"
