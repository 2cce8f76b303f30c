#!/usr/bin/env bash
# An 8192-wide level set, bricked and viewed (issues 12 and 13). One mesh of the issue
# reporter's size class (bench/make_mesh.py: 160 icospheres and a torus in a box of aspect
# 8192:5223:3076) made into a level set by `vdb_tool -mesh2ls d=W w=3` at each width, then:
#   - the grid's own peak RSS (`vdb_tool -read F delayed=0`: the whole grid in memory),
#   - `brickray brick F.vdb F.brk --quiet` (time, peak RSS), `brickray info F.brk --json`,
#   - the default view (default camera, default LOD bias) under `--gpu-budget 1024`:
#     `--max-frames 1` (the first frame) and `--max-frames 100` (until final), 512x512 iso 0.
# The oracle: the first width's volume rendered in core (no budget: level 0 everywhere) with
# the same camera; every streamed image's hit mask against it (bench/hit_mask_iou.py: IoU and
# coverage). The default camera frames the volume's box, and every width's box is the mesh's
# bounding box, so the images overlay. Last, the widest volume under `--gpu-budget 16`.
# Renders use a black background, so that a hit is any pixel that is not black.
# Each .vdb is made once (kept, with its time, as WORKDIR/mesh_W.vdb and mesh_W.vdb.t).
# Times include the process's start; on a shared 2-core machine they are noisy, RSS is not.
# Writes WORKDIR/big_levelset.csv.
#
# usage: bench/big_levelset.sh BRICKRAY WORKDIR [WIDTHS="1024 8192"]
here=$(cd "$(dirname "$0")" && pwd)
set -eu
brickray=$(realpath "$1")
work="$2"
widths="${3:-1024 8192}"
command -v vdb_tool >/dev/null || { echo "big_levelset.sh: needs vdb_tool (apt-get install libopenvdb-tools)" >&2; exit 1; }
mkdir -p "$work"
cd "$work"
csv="$work/big_levelset.csv"
{
  echo "# bench/big_levelset.sh: $(nproc) cores, $(free -g | awk '/Mem:/ {print $2}') GiB, load before $(cut -d' ' -f1-3 /proc/loadavg), $(date -u +%FT%TZ)"
  echo "# $("$brickray" --version)"
  echo "width,dims,active_voxels,vdb_bytes,vdb_s,vdb_rss_mib,grid_rss_mib,brick_s,brick_rss_mib,brk_bytes,levels,l0_bricks,l0_data,l0_constant,l0_empty,first_s,first_rss_mib,final_s,final_rss_mib,frames,final,level_shift,iou,coverage"
} > "$csv"
measure() {  # measure OUT CMD...: runs CMD, writes "seconds peak_rss_kib" to OUT
  local out="$1"; shift
  /usr/bin/time -f "%e %M" -o "$out" "$@" >/dev/null
}
json() {  # json FILE EXPR: a Python expression over the JSON object j
  /usr/bin/python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print($2)" "$1"
}
[ -f mesh.obj ] || /usr/bin/python3 "$here/make_mesh.py" mesh.obj
view=(--size 512x512 --mode iso --iso 0 --background 0,0,0)
ref=""
for w in $widths; do
  vdb="mesh_$w.vdb" brk="mesh_$w.brk"
  if [ ! -f "$vdb" ] || [ ! -f "$vdb.t" ]; then
    measure "$vdb.t" vdb_tool -read mesh.obj -mesh2ls d="$w" w=3 -write "mesh_$w.part.vdb"
    mv "mesh_$w.part.vdb" "$vdb"
  fi
  active=$(vdb_tool -read "$vdb" -print 2>&1 | sed -n 's/.*voxels = \([0-9]*\).*/\1/p' | head -1)
  measure grid.t vdb_tool -read "$vdb" delayed=0
  rm -f "$brk"
  measure brick.t "$brickray" brick "$vdb" "$brk" --quiet
  "$brickray" info "$brk" --json > "info_$w.json"
  if [ -z "$ref" ]; then  # the oracle: in core, level 0, same camera
    ref="ref_$w.png"
    "$brickray" render --volume "$brk" "${view[@]}" --out "$ref" >/dev/null
  fi
  stream=(render --volume "$brk" --gpu-budget 1024 "${view[@]}")
  measure first.t "$brickray" "${stream[@]}" --max-frames 1 --out "first_$w.png"
  measure final.t "$brickray" "${stream[@]}" --max-frames 100 --out "final_$w.png" --stats-json "final_$w.json"
  read -r iou coverage _ < <(/usr/bin/python3 "$here/hit_mask_iou.py" "$ref" "final_$w.png")
  read -r vs vk < "$vdb.t"; read -r gs gk < grid.t; read -r bs bk < brick.t
  read -r fs fk < first.t; read -r ls lk < final.t
  i="info_$w.json" f="final_$w.json"
  echo "$w,$(json "$i" '"x".join(map(str, j["dims"]))'),$active,$(stat -c %s "$vdb"),$vs,$((vk / 1024)),$((gk / 1024)),$bs,$((bk / 1024)),$(stat -c %s "$brk"),$(json "$i" 'len(j["levels"])'),$(json "$i" 'j["levels"][0]["bricks"]'),$(json "$i" 'j["levels"][0]["data_bricks"]'),$(json "$i" 'j["levels"][0]["constant_bricks"]'),$(json "$i" 'j["levels"][0]["empty_bricks"]'),$fs,$((fk / 1024)),$ls,$((lk / 1024)),$(json "$f" 'j["frames"]'),$(json "$f" 'str(j["final"]).lower()'),$(json "$f" 'j["level_shift"]'),$iou,$coverage" | tee -a "$csv"
done
# A budget far below the view's working set: the view is drawn coarser, never blank.
measure small.t "$brickray" render --volume "$brk" --gpu-budget 16 "${view[@]}" --max-frames 100 --out "budget16_$w.png" --stats-json "budget16_$w.json"
read -r iou coverage hits _ < <(/usr/bin/python3 "$here/hit_mask_iou.py" "$ref" "budget16_$w.png")
read -r ss sk < small.t
echo "# --gpu-budget 16 at $w: $ss s, $((sk / 1024)) MiB, frames $(json "budget16_$w.json" 'j["frames"]'), final $(json "budget16_$w.json" 'str(j["final"]).lower()'), level_shift $(json "budget16_$w.json" 'j["level_shift"]'), hit pixels $hits, iou $iou, coverage $coverage" | tee -a "$csv"
echo "$csv"
