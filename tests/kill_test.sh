#!/usr/bin/env bash
# A real kill -9 at random moments while brickray writes: `brick` (a .brk) and `render` (a PNG
# and its --stats JSON). After every kill the target must be absent or byte-identical to a
# complete file (the previous one, or the new one when the kill came after the rename), never
# a partial one; the only other thing allowed in the folder is a stray `<target>.tmp-*`
# temporary (what a kill before the rename leaves; see docs/RELIABILITY.md, "Writing files").
# The moments are drawn from [0, 1.2 x the duration of an uninterrupted run], seeded: the seed
# is printed, and BRICKRAY_KILL_SEED=N reruns the same moments.
set -u
brickray="$1"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
. "$(dirname "$0")/cli_helpers.sh"  # fail

seed="${BRICKRAY_KILL_SEED:-$(($(date +%s%N) % 1000000))}"
# Kills per kind: 6 (3 without a previous file); CI-sized (BRICKRAY_TEST_QUICK, as CI
# runs) 2 (1), one at a random moment and one where the writing and the rename happen.
rounds=6 fresh_rounds=3
if [ -n "${BRICKRAY_TEST_QUICK:-}" ] && [ "${BRICKRAY_TEST_QUICK}" != 0 ]; then rounds=2 fresh_rounds=1; fi
echo "kill_test: seed $seed (rerun with BRICKRAY_KILL_SEED=$seed)"
RANDOM=$seed

now_ms() { date +%s%3N; }

# timed ARGS...: runs brickray ARGS to completion; prints its duration in milliseconds.
timed() {
  local start
  start=$(now_ms)
  "$brickray" "$@" >/dev/null 2>&1 || fail "uninterrupted run '$*' failed"
  echo $(($(now_ms) - start))
}

# kill_at MS ARGS...: starts brickray ARGS, sends SIGKILL after MS milliseconds (if still
# running) and reaps it.
kill_at() {
  local ms="$1"; shift
  "$brickray" "$@" >/dev/null 2>&1 &
  local pid=$!
  sleep "$(printf '%d.%03d' $((ms / 1000)) $((ms % 1000)))"
  kill -KILL "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
}

# random_moment DURATION_MS ROUND: a moment in [0, 1.2 x DURATION_MS]; on even rounds in
# [0.8, 1.2 x DURATION_MS], where the writing and the rename happen (a render spends most of
# its time before it writes anything).
random_moment() {
  local r=$(((RANDOM * 32768 + RANDOM) % ($1 * 2 / 5 + 1)))
  if [ $(($2 % 2)) -eq 0 ]; then echo $(($1 * 4 / 5 + r)); else echo $((r * 3)); fi
}

# complete_stats FILE: a whole --stats JSON (its timings differ run to run, so no byte
# oracle): one line from {"frame_ms": to the last key's value and }, ending in a newline.
complete_stats() {
  [ "$(wc -l <"$1")" -eq 1 ] && [ "$(tail -c 1 "$1" | od -An -tx1 | tr -d ' ')" = 0a ] &&
    grep -qx '{"frame_ms": .*, "skipmap_ms": [-+.0-9e]*}' "$1"
}

# check_outcome LABEL TARGET ALLOWED...: TARGET is absent (only if "absent" is among ALLOWED),
# byte-identical to an ALLOWED file, or accepted by an ALLOWED "valid:FUNCTION". Strays may
# only be TARGET.tmp-*; they are counted and removed for the next round.
strays=0 outcome=
check_outcome() {
  local label="$1" target="$2"; shift 2
  local allowed_absent=0 matched=0 f
  outcome=partial
  for f in "$@"; do
    [ -e "$target" ] || { [ "$f" = absent ] && allowed_absent=1; continue; }
    case "$f" in
      absent) ;;
      valid:*) "${f#valid:}" "$target" && matched=1 && outcome="${f#valid:}" ;;
      *) cmp -s "$target" "$f" && matched=1 && outcome=$(basename "$f") ;;
    esac
  done
  [ -e "$target" ] || outcome=absent
  if [ -e "$target" ]; then
    [ $matched = 1 ] || fail "$label: $target ($(stat -c %s "$target") bytes) is not a complete file"
  else
    [ $allowed_absent = 1 ] || fail "$label: $target is gone (the previous file must stay)"
  fi
  for f in "$target".tmp-*; do
    [ -e "$f" ] || continue
    strays=$((strays + 1))
    rm -f "$f"
  done
}

# The check itself must catch a partial file: a cut copy of a complete one is rejected.
mkdir "$out/self"
printf '{"frame_ms": 1, "skipmap_ms": 0}\n' >"$out/self/whole.json"
head -c 20 "$out/self/whole.json" >"$out/self/cut.json"
complete_stats "$out/self/whole.json" || fail "complete_stats rejects a whole stats file"
before=$failures
check_outcome "self-check" "$out/self/cut.json" absent "$out/self/whole.json" valid:complete_stats >/dev/null
[ $failures -eq $((before + 1)) ] || fail "check_outcome accepted a partial file"
failures=$before

# .brk: the previous file is a 1-level lz4 rock, the new one a full-pyramid zstd rock; the
# input is large enough that bricking takes a second or more.
src=gen:rock:160
mkdir "$out/brk"
prev="$out/previous.brk" next="$out/complete.brk" target="$out/brk/volume.brk"
"$brickray" brick --quiet "$src" "$prev" --codec lz4 --levels 1 || fail "brick (previous)"
ms=$(timed brick --quiet "$src" "$next" --codec zstd)
echo "kill_test: brick $src takes ${ms} ms uninterrupted"
for round in $(seq "$rounds"); do
  cp "$prev" "$target"
  t=$(random_moment "$ms" "$round")
  kill_at "$t" brick --quiet --force "$src" "$target" --codec zstd
  listing=$(ls "$out/brk" | tr '\n' ' ')
  check_outcome "brick round $round (kill at $t ms)" "$target" "$prev" "$next"
  echo "kill_test: brick round $round: SIGKILL at ${t} ms: $outcome; $listing"
  [ -e "$target" ] && ! "$brickray" verify --quiet "$target" >/dev/null 2>&1 &&
    fail "brick round $round: $target does not verify"
done
for round in $(seq "$fresh_rounds"); do  # no previous file: none or the complete new one
  rm -f "$target"
  t=$(random_moment "$ms" "$round")
  kill_at "$t" brick --quiet "$src" "$target" --codec zstd
  listing=$(ls "$out/brk" | tr '\n' ' ')
  check_outcome "fresh brick round $round (kill at $t ms)" "$target" absent "$next"
  echo "kill_test: fresh brick round $round: SIGKILL at ${t} ms: $outcome; $listing"
done

# render: a PNG and the --stats JSON, each either the previous or the complete new one.
mkdir "$out/img"
volume=gen:vessels:64
render_args=(render --volume "$volume" --size 384x384)
"$brickray" "${render_args[@]}" --orbit 90,20,2 --out "$out/previous.png" \
  --stats-json "$out/previous.json" >/dev/null 2>&1 || fail "render (previous)"
ms=$(timed "${render_args[@]}" --out "$out/complete.png" --stats-json "$out/complete.json")
complete_stats "$out/complete.json" || fail "the stats check rejects a complete file: $(cat "$out/complete.json")"
echo "kill_test: render takes ${ms} ms uninterrupted"
# The oracle needs a deterministic renderer: a second run must give the same bytes.
"$brickray" "${render_args[@]}" --out "$out/again.png" >/dev/null 2>&1
cmp -s "$out/again.png" "$out/complete.png" || fail "two renders differ; the check cannot work"
for round in $(seq "$rounds"); do
  cp "$out/previous.png" "$out/img/frame.png"
  cp "$out/previous.json" "$out/img/stats.json"
  t=$(random_moment "$ms" "$round")
  kill_at "$t" "${render_args[@]}" --out "$out/img/frame.png" --stats-json "$out/img/stats.json"
  listing=$(ls "$out/img" | tr '\n' ' ')
  check_outcome "render round $round (kill at $t ms)" "$out/img/frame.png" \
    "$out/previous.png" "$out/complete.png"
  echo "kill_test: render round $round: SIGKILL at ${t} ms: image $outcome; $listing"
  check_outcome "render stats round $round (kill at $t ms)" "$out/img/stats.json" \
    "$out/previous.json" valid:complete_stats
done

echo "kill_test: $strays stray temporaries (<target>.tmp-*) left by kills before the rename"
[ $failures -eq 0 ] || { echo "kill_test: $failures failures"; exit 1; }
echo "kill_test: ok"
