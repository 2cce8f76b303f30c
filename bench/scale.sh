#!/usr/bin/env bash
# How bricking and the first image grow with the width of a sparse volume (issue 13): level
# sets of one dodecahedron (vdb_tool -platonic, narrow band of 3 voxels) at growing widths.
# For each: the .vdb made, `brickray brick` (time, peak RSS, .brk size), then
# `render --gpu-budget 1024 --size 512x512 --mode iso --iso 0`: one frame (time to the first
# frame, peak RSS) and until final (time, frames, peak RSS). The occupied voxels grow with the
# surface (width^2), the box with width^3: what follows which is the point.
# Times include the process's start, opening the file and building page tables and skip maps;
# the last four columns split the first frame's run into those parts (its --stats-json).
# Writes WORKDIR/scale.csv and, with matplotlib, WORKDIR/scale.png (bench/plot_scale.py).
# Timing noise on shared 2-core machines is large: compare within one run.
#
# With MESH (an .obj), level sets of that mesh instead (vdb_tool -mesh2ls d=WIDTH w=3): the
# dodecahedron needs more than 24 GB in vdb_tool at 8192 wide, a mesh about 8 GB
# (bench/make_mesh.py makes one).
#
# usage: bench/scale.sh BRICKRAY [WIDTHS="256 512 1024 2048"] [WORKDIR=/tmp/brickray-scale] [MESH]
here=$(cd "$(dirname "$0")" && pwd)
set -eu
brickray=$(realpath "$1")
widths="${2:-256 512 1024 2048}"
work="${3:-/tmp/brickray-scale}"
mesh="${4:-}"
[ -z "$mesh" ] || mesh=$(realpath "$mesh")
. "$here/sparse_common.sh"
needs_vdb_tool scale.sh
mkdir -p "$work"
cd "$work"
csv="$work/scale${mesh:+_mesh}.csv"
csv_preamble scale.sh "$brickray" \
  "width,dims,vdb_bytes,brk_bytes,brick_s,brick_rss_mib,first_s,first_rss_mib,final_s,final_rss_mib,frames,final,open_file_ms,open_maps_ms,open_residency_ms,first_frame_ms" > "$csv"
for w in $widths; do
  if [ -n "$mesh" ]; then
    vdb="mesh_$w.vdb" brk="mesh_$w.brk"
    [ -f "$vdb" ] || vdb_tool -read "$mesh" -mesh2ls d="$w" w=3 -write "$vdb" >/dev/null
  else
    vdb="ico_$w.vdb" brk="ico_$w.brk"
    [ -f "$vdb" ] || vdb_tool -platonic faces=12 dim="$w" scale=2 center=0.3,-1.1,0.7 -write "$vdb" >/dev/null
  fi
  rm -f "$brk"
  measure brick.t "$brickray" brick "$vdb" "$brk" --quiet
  view=(render --volume "$brk" --gpu-budget 1024 --size 512x512 --mode iso --iso 0 --orbit 30,20,2.2)
  measure first.t "$brickray" "${view[@]}" --max-frames 1 --out "first_$w.png" --stats-json first.json
  measure final.t "$brickray" "${view[@]}" --max-frames 100 --out "final_$w.png" --stats-json final.json
  dims=$("$brickray" info "$brk" --json | python3 -c 'import json,sys; d=json.load(sys.stdin)["dims"]; print("x".join(map(str,d)))')
  frames=$(python3 -c 'import json; print(json.load(open("final.json"))["frames"])')
  final=$(python3 -c 'import json; print(str(json.load(open("final.json"))["final"]).lower())')
  # Where the time to the first image went: the file's index, the skip maps, the residency
  # manager (page tables, pool, pinned levels), the first frame (GPU work is glFinish'd).
  parts=$(python3 -c 'import json; d=json.load(open("first.json")); print(",".join("%.0f" % d[k] for k in ("open_file_ms","open_maps_ms","open_residency_ms","first_frame_ms")))')
  read -r bs bk < brick.t; read -r fs fk < first.t; read -r ls lk < final.t
  echo "$w,$dims,$(stat -L -c %s "$vdb"),$(stat -c %s "$brk"),$bs,$((bk / 1024)),$fs,$((fk / 1024)),$ls,$((lk / 1024)),$frames,$final,$parts" | tee -a "$csv"
done
if /usr/bin/python3 -c "import matplotlib" 2>/dev/null; then
  /usr/bin/python3 "$here/plot_scale.py" "$csv" "${csv%.csv}.png"
else
  echo "# no chart: apt-get install python3-matplotlib" >&2
fi
echo "$csv"
