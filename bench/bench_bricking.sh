#!/usr/bin/env bash
# Bricking throughput against reading the file: writes a raw u8 and a raw u16 volume of the
# given size (a tiny C writer compiled on the fly: smooth blobs, a thin shell and noise in a
# cylinder, zero outside, so that compression and constant bricks behave like real data),
# then for each: drops the page cache, times `cat FILE > /dev/null` (the read bandwidth), a copy
# with `dd oflag=direct` to the same disk (what any tool that writes its input's size can reach
# at best), then `brickray brick --codec none`, `lz4` and `zstd`, each cold, with its peak RSS.
# Writes WORKDIR/bricking.csv and, with matplotlib, WORKDIR/bricking.png (bench/plot_bricking.py).
# Timing noise on shared 2-core machines is large: compare the ratios of one run, not the
# absolute seconds across runs.
#
# usage: bench/bench_bricking.sh BRICKRAY [GIB=2] [WORKDIR=/tmp/brickray-bench]
here=$(cd "$(dirname "$0")" && pwd)
set -eu
brickray=$(realpath "$1")
gib="${2:-2}"
work="${3:-/tmp/brickray-bench}"
mkdir -p "$work"
cd "$work"
echo "# bench_bricking: ${gib} GiB per volume in $work ($(nproc) cores)"
df -h "$work" | tail -1 | awk '{print "# free space: " $4}'
# Other work on the machine makes the bricking runs CPU-starved (reads are not): say how much.
echo "# load average before: $(cut -d' ' -f1-3 /proc/loadavg)"

cat > rawgen.c <<'CEOF'
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
int main(int argc, char** argv) {
    if (argc != 6) return 2;
    int X = atoi(argv[1]), Y = atoi(argv[2]), Z = atoi(argv[3]), bytes = argv[4][1] == '8' ? 1 : 2;
    FILE* f = fopen(argv[5], "wb");
    if (!f) { perror(argv[5]); return 1; }
    size_t plane = (size_t)X * Y;
    unsigned char* buf = malloc(plane * bytes);
    float r0 = 0.45f * (X < Y ? X : Y);
    for (int z = 0; z < Z; ++z) {
        for (int y = 0; y < Y; ++y)
            for (int x = 0; x < X; ++x) {
                float dx = x - 0.5f * X, dy = y - 0.5f * Y, r = sqrtf(dx * dx + dy * dy), v = 0.0f;
                uint32_t h = (uint32_t)x * 0x9e3779b1u ^ (uint32_t)y * 0x85ebca77u ^ (uint32_t)z * 0xc2b2ae3du;
                h ^= h >> 15, h *= 0x2c1b3c6du, h ^= h >> 12;
                if (r < r0) v = 0.5f + 0.3f * sinf(x * 0.05f) * cosf(y * 0.07f + z * 0.03f) + 0.05f * (h & 255) / 255.0f;
                if (fabsf(r - 0.8f * r0) < 2.0f) v = 1.0f;
                size_t i = (size_t)y * X + x;
                if (bytes == 1) buf[i] = (unsigned char)(v * 255.0f);
                else ((uint16_t*)buf)[i] = (uint16_t)(v * 4095.0f);
            }
        if (fwrite(buf, bytes, plane, f) != plane) { perror(argv[5]); return 1; }
    }
    return fclose(f) != 0;
}
CEOF
cc -O2 -o rawgen rawgen.c -lm

drop_caches() {
  sync
  if ! (echo 3 > /proc/sys/vm/drop_caches) 2>/dev/null; then
    echo "# warning: cannot drop the page cache (not root?): reads may come from memory"
  fi
}

# run LABEL CMD...: prints seconds and peak RSS (MiB) of CMD, cold cache.
run() {
  local label="$1"; shift
  drop_caches
  local t0 t1 rss
  t0=$(date +%s.%N)
  if [ -x /usr/bin/time ]; then
    rss=$(/usr/bin/time -f "%M" "$@" 2>&1 >/dev/null | tail -1)
  else
    "$@" >/dev/null; rss=0
  fi
  t1=$(date +%s.%N)
  echo "$label $(echo "$t1 - $t0" | bc) $((rss / 1024))"
}

csv="$work/bricking.csv"
csv_tmp=$(mktemp "$csv.tmp-XXXXXX")  # unique, renamed onto $csv when every row is in
chmod 644 "$csv_tmp"
echo "type,dims,bytes,run,seconds,mb_per_s,time_vs_cat,rss_mib,output_ratio" > "$csv_tmp"
results=()
for type in u8 u16; do
  bytes=$([ $type = u8 ] && echo 1 || echo 2)
  # X = Y = 1024 (a realistic plane), Z from the size.
  z=$(( gib * 1024 * 1024 * 1024 / (1024 * 1024 * bytes) ))
  raw="vol_${type}.raw"
  [ -s "$raw" ] && [ "$(stat -c %s "$raw")" -eq $((1024 * 1024 * z * bytes)) ] || ./rawgen 1024 1024 $z $type "$raw"
  size=$((1024 * 1024 * z * bytes))
  opts=(--quiet --force --format raw --dims 1024,1024,$z --type $type)
  read -r _ cat_s cat_rss < <(run cat cat "$raw")
  read -r _ copy_s copy_rss < <(run copy dd if="$raw" of=copy.raw bs=16M oflag=direct status=none)
  rm -f copy.raw
  row="| $type 1024x1024x$z | $(printf %.1f "$(echo "$size / 1073741824" | bc -l)") GiB"
  for label in cat copy none lz4 zstd; do
    case $label in
      cat) s=$cat_s rss=$cat_rss out=$raw ;;
      copy) s=$copy_s rss=$copy_rss out=$raw ;;
      *) read -r _ s rss < <(run "$label" "$brickray" brick "${opts[@]}" --codec "$label" "$raw" "out_$label.brk")
         out="out_$label.brk" ;;
    esac
    mbs=$(echo "$size / $s / 1000000" | bc -l)
    ratio=$(echo "$s / $cat_s" | bc -l)
    outr=$(echo "$(stat -c %s "$out") / $size" | bc -l)
    printf "%s,1024x1024x%d,%d,%s,%.3f,%.1f,%.3f,%d,%.4f\n" $type $z $size $label "$s" "$mbs" "$ratio" "$rss" "$outr" >> "$csv_tmp"
    row+=" | $(printf "%.1f s, %.0f MB/s, %.2fx cat's time, %d MiB RSS" "$s" "$mbs" "$ratio" "$rss")"
    [ "$label" = cat ] || [ "$label" = copy ] || rm -f "out_$label.brk"
  done
  results+=("$row |")
done
mv "$csv_tmp" "$csv"
echo "# load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "| volume | size | read (cat) | copy (dd oflag=direct) | brick --codec none | brick --codec lz4 | brick --codec zstd |"
echo "|---|---|---|---|---|---|---|"
printf '%s\n' "${results[@]}"
echo "# csv: $csv"
if /usr/bin/python3 -c "import matplotlib" 2>/dev/null; then
  /usr/bin/python3 "$here/plot_bricking.py" "$csv" "$work/bricking.png"
  echo "# chart: $work/bricking.png"
else
  echo "# no chart: apt-get install python3-matplotlib"
fi
