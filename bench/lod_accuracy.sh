#!/usr/bin/env bash
# Accuracy of a level of detail, measured right (issue 12): each streamed image at LOD bias B
# against the level-0 image supersampled 4x4 (box-filtered: a 1-ray-per-pixel level-0 image is
# itself aliased) and against the 1-ray level-0 image, with frame time and bytes read, in DVR
# and iso, for each dataset. Writes OUT/lod_accuracy.csv and the chart OUT/lod_accuracy.png.
#   bench/lod_accuracy.sh BUILD OUT [DATASETS]   DATASETS: comma list of mri,ct,levelset,shell,
#                                                shell2048 (the 8 GiB shell; not in the default)
# The references are the GPU's level 0 in core, except for the 8 GiB shell, whose level-0
# working set is over llvmpipe's one 2 GiB texture: its references are the CPU oracle reading the
# file brick by brick (render --reference), at 256^2 with 2x2 rays per pixel (the same ray
# spacing in voxels as 4x4 at 128^2; 4x4 at 256^2 would take about 30 minutes per mode here).
# BUILD is the release build folder; the real volumes come from scripts/fetch_data.sh; the level
# set is vdb_tool's dodecahedron of issue 12 (libopenvdb-tools). Needs /usr/bin/python3 with
# numpy and matplotlib (python3-numpy, python3-matplotlib).
set -euo pipefail
build="${1:?usage: lod_accuracy.sh BUILD OUT [DATASETS]}"
out="${2:?usage: lod_accuracy.sh BUILD OUT [DATASETS]}"
datasets=",${3:-mri,ct,levelset,shell},"
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/.." && pwd)"
brickray="$build/tools/brickray"
size=384
budget=1024
biases="-2 -1 0 1 2"
ss=4    # rays per pixel and axis of the supersampled reference
ref=()  # how the references are rendered: the GPU in core, or (--reference) the CPU oracle
mkdir -p "$out"
csv="$out/lod_accuracy.csv"
want() { [[ "$datasets" == *",$1,"* ]]; }

brick() {  # SOURCE OUTPUT [options]: bricks once
  local src="$1" dst="$2"
  shift 2
  [ -s "$dst" ] || "$brickray" brick "$src" "$dst" --quiet "$@"
}

# One dataset x mode: the two references, then one streamed frame per bias.
measure() {  # NAME BRK MODE ORBIT [render options]
  local name="$1" brk="$2" mode="$3" orbit="$4"
  shift 4
  local dir="$out/$name-$mode"
  mkdir -p "$dir"
  local common=(--volume "$brk" --mode "$mode" --orbit "$orbit" --size "${size}x$size" --background 0,0,0 "$@")
  "$brickray" render "${common[@]}" "${ref[@]}" --supersample "$ss" --out "$dir/ref_ss.png" >/dev/null
  "$brickray" render "${common[@]}" "${ref[@]}" --out "$dir/ref_1.png" --stats-json "$dir/ref_1.json" >/dev/null
  for bias in $biases; do
    "$brickray" render "${common[@]}" --gpu-budget "$budget" --lod-bias "$bias" \
      --out "$dir/lod_$bias.png" --stats-json "$dir/lod_$bias.json" >/dev/null 2>"$dir/lod_$bias.log"
  done
  local how="gpu ${ss}x$ss"
  [ ${#ref[@]} -eq 0 ] || how="cpu ${ss}x$ss"
  /usr/bin/python3 "$here/lod_accuracy.py" row "$name" "$mode" "$dir" "$size" "$how" $biases >>"$csv"
}

{
  echo "# $("$brickray" --version) on $(nproc) cores (${BRICKRAY_GL:-Mesa llvmpipe}), ${size}x$size unless the size column says, budget $budget MiB, step 0.5"
  echo "dataset,mode,lod_bias,psnr_ss4,psnr_1spp,iou,frame_ms,bytes_read,bricks_resident,level_shift,final,ref_frame_ms,size,reference"
} >"$csv"

work="$out/volumes"
mkdir -p "$work"
if want mri; then
  brick "$root/data-cache/ch2better.nii.gz" "$work/mri.brk"
  measure mri "$work/mri.brk" dvr 200,15,2.2 --tf default
  measure mri "$work/mri.brk" iso 200,15,2.2 --tf bone --iso 80
fi
if want ct; then
  brick "$root/data-cache/stent_128x128x256_i16.nhdr" "$work/ct.brk"
  measure ct "$work/ct.brk" dvr 30,20,2.2 --tf vessels
  measure ct "$work/ct.brk" iso 30,20,2.2 --tf bone --iso 300
fi
if want levelset; then
  [ -s "$work/ico.vdb" ] || vdb_tool -platonic f=12 d=700 s=2 c=0.3,-1.1,0.7 -write "$work/ico.vdb" >/dev/null
  brick "$work/ico.vdb" "$work/ico.brk"
  measure levelset "$work/ico.brk" iso 30,20,2.2 --iso 0 --tf bone
  measure levelset "$work/ico.brk" dvr 30,20,2.2 --tf 'points:0,0;0.45,0;0.5,0.08;0.55,0;1,0'
fi
if want shell; then
  brick gen:shell:512 "$work/shell512.brk"
  measure shell "$work/shell512.brk" dvr 30,20,2.2 --tf ramp:0.95:1
  measure shell "$work/shell512.brk" iso 30,20,2.2 --tf bone --iso 240
fi
if want shell2048; then  # 2048^3 u8, 8 GiB dense; bricking takes about 8 minutes here
  brick gen:shell:2048 "$work/shell2048.brk"
  size=256 ss=2 ref=(--reference)
  measure shell2048 "$work/shell2048.brk" dvr 30,20,2.2 --tf ramp:0.95:1
  measure shell2048 "$work/shell2048.brk" iso 30,20,2.2 --tf bone --iso 240
  size=384 ss=4 ref=()
fi
/usr/bin/python3 "$here/lod_accuracy.py" chart "$csv" "$out/lod_accuracy.png"
echo "# $csv, chart $out/lod_accuracy.png" >&2
