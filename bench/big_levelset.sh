#!/usr/bin/env bash
# An 8192-wide level set, bricked and viewed (issues 12 and 13). One mesh of the issue
# reporter's size class (bench/make_mesh.py: 160 icospheres and a torus in a box of aspect
# 8192:5223:3076) made into a level set by `vdb_tool -mesh2ls d=W w=3` at each width, then:
#   - the grid's own peak RSS (`vdb_tool -read F delayed=0`: the whole grid in memory),
#   - `brickray brick F.vdb F.brk --quiet` (time, peak RSS), `brickray info F.brk --json`,
#   - the default view (default camera, default LOD bias) under `--gpu-budget 1024`:
#     `--max-frames 1` (the first frame) and `--max-frames 100` (until final), 512x512 iso 0.
# The oracle: the first width's volume rendered in core (no budget: level 0 everywhere) under
# each width's default camera (bench/default_camera.py); each streamed image's hit mask
# against it (bench/hit_mask_iou.py: IoU and coverage). Each width's box is the mesh's bounding
# box plus a band of 3 of its own voxels, so the default cameras differ by up to 0.6% (a pixel
# at the image's edge); with one camera the images overlay. Last, the widest volume under
# `--gpu-budget 16`.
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
. "$here/sparse_common.sh"
needs_vdb_tool big_levelset.sh
mkdir -p "$work"
cd "$work"
csv="$work/big_levelset.csv"
csv_preamble big_levelset.sh "$brickray" \
  "width,dims,active_voxels,vdb_bytes,vdb_s,vdb_rss_mib,grid_rss_mib,brick_s,brick_rss_mib,brk_bytes,levels,l0_bricks,l0_data,l0_constant,l0_empty,first_s,first_rss_mib,final_s,final_rss_mib,frames,final,level_shift,iou,coverage" > "$csv"
json() {  # json FILE EXPR: a Python expression over the JSON object j
  /usr/bin/python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print($2)" "$1"
}
[ -f mesh.obj ] || /usr/bin/python3 "$here/make_mesh.py" mesh.obj
view=(--size 512x512 --mode iso --iso 0 --background 0,0,0)
refbrk=""
rm -f rows.tmp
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
  [ -n "$refbrk" ] || refbrk="mesh_$w.brk"
  stream=(render --volume "$brk" --gpu-budget 1024 "${view[@]}")
  measure first.t "$brickray" "${stream[@]}" --max-frames 1 --out "first_$w.png"
  measure final.t "$brickray" "${stream[@]}" --max-frames 100 --out "final_$w.png" --stats-json "final_$w.json"
  read -r vs vk < "$vdb.t"; read -r gs gk < grid.t; read -r bs bk < brick.t
  read -r fs fk < first.t; read -r ls lk < final.t
  i="info_$w.json" f="final_$w.json"
  echo "$w,$(json "$i" '"x".join(map(str, j["dims"]))'),$active,$(stat -c %s "$vdb"),$vs,$((vk / 1024)),$((gk / 1024)),$bs,$((bk / 1024)),$(stat -c %s "$brk"),$(json "$i" 'len(j["levels"])'),$(json "$i" 'j["levels"][0]["bricks"]'),$(json "$i" 'j["levels"][0]["data_bricks"]'),$(json "$i" 'j["levels"][0]["constant_bricks"]'),$(json "$i" 'j["levels"][0]["empty_bricks"]'),$fs,$((fk / 1024)),$ls,$((lk / 1024)),$(json "$f" 'j["frames"]'),$(json "$f" 'str(j["final"]).lower()'),$(json "$f" 'j["level_shift"]')" >> rows.tmp
done
# The oracle of each width W: the narrowest volume in core (level 0) under W's default camera.
while IFS=, read -r -u 3 rw rest; do
  camera=$(/usr/bin/python3 "$here/default_camera.py" "info_$rw.json")
  "$brickray" render --volume "$refbrk" "${view[@]}" --camera "$camera" --out "reference_$rw.png" >/dev/null
  read -r iou coverage _ < <(/usr/bin/python3 "$here/hit_mask_iou.py" "reference_$rw.png" "final_$rw.png")
  echo "$rw,$rest,$iou,$coverage" | tee -a "$csv"
  [ -n "${narrowest:-}" ] || narrowest=$rw
done 3< rows.tmp
read -r iou coverage _ < <(/usr/bin/python3 "$here/hit_mask_iou.py" "reference_$narrowest.png" "final_$w.png")
echo "# final_$w against reference_$narrowest (the narrowest volume's own default camera): iou $iou, coverage $coverage" | tee -a "$csv"
# Budgets far below the view's working set: the view is drawn coarser, never blank; a budget
# that cannot hold even the fixed parts is refused with one line.
for b in 16 128; do
  out="budget${b}_$w"
  if measure small.t "$brickray" render --volume "$brk" --gpu-budget "$b" "${view[@]}" --max-frames 100 --out "$out.png" --stats-json "$out.json" 2> "$out.err"; then
    read -r iou coverage hits _ < <(/usr/bin/python3 "$here/hit_mask_iou.py" "reference_$w.png" "$out.png")
    read -r ss sk < small.t
    echo "# --gpu-budget $b at $w: $ss s, $((sk / 1024)) MiB, frames $(json "$out.json" 'j["frames"]'), final $(json "$out.json" 'str(j["final"]).lower()'), level_shift $(json "$out.json" 'j["level_shift"]'), hit pixels $hits, iou $iou, coverage $coverage" | tee -a "$csv"
  else
    echo "# --gpu-budget $b at $w: refused after $(tail -1 small.t | cut -d' ' -f1) s: $(grep error "$out.err" | tail -1)" | tee -a "$csv"
  fi
done
echo "$csv"
