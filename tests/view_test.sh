#!/usr/bin/env bash
# brickray view driven by a script under Xvfb, as a person would not: two screenshots (before
# and after an orbit and a transfer-function change) exist, are not black and differ; the
# window screenshot holds the panel; bad scripts fail with one line naming the file and action.
# Fails (never skips) when Xvfb is missing: scripts/setup.sh installs xvfb and xauth.
set -u
brickray="$1"
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
command -v xvfb-run >/dev/null || { echo "FAIL: xvfb-run not found (apt-get install xvfb xauth)"; exit 1; }
python=$(command -v python3 || command -v /usr/bin/python3) || { echo "FAIL: python3 not found"; exit 1; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

view() {  # view ARGS...: the viewer in a fresh virtual display
  xvfb-run -a -s "-screen 0 800x600x24" "$brickray" view "$@"
}

# PNG statistics with the standard library alone (pngstat.py): "W H MEAN" of an 8-bit RGB(A) PNG,
# or, with two files, the fraction of bytes that differ.
pngstat() { "$python" "$(dirname "$0")/pngstat.py" "$@"; }

cat > "$out/script.json" <<JSON
{"actions":[{"wait":"final"},{"screenshot":"$out/a.png"},
            {"orbit":[70,15]},{"zoom":1.3},{"pan":[0.05,0]},{"tf":"ramp:0.3:0.9"},
            {"wait":"final"},{"screenshot":"$out/b.png"},{"screenshot":"$out/window.png","window":true},
            {"mode":"iso","iso":120},{"method":"chebyshev-aniso"},{"wait":"final"}]}
JSON
printed=$(view gen:vessels:64 --size 320x240 --script "$out/script.json" --screenshot "$out/end.png" --debug-gl) ||
  fail "scripted view exited non-zero"
for f in a b window end; do [ -s "$out/$f.png" ] || fail "no $f.png written"; done
[ "$(printf '%s\n' "$printed" | head -1)" = "$out/a.png" ] || fail "view printed '$printed', not the screenshot paths"
if [ -s "$out/a.png" ] && [ -s "$out/b.png" ]; then
  for f in a b end; do
    read -r w h mean <<<"$(pngstat "$out/$f.png")"
    [ "$w $h" = "320 240" ] || fail "$f.png is ${w}x$h, not the window's 320x240"
    # The background is 0.08 (20/255); a volume in view lifts the mean well above it.
    "$python" -c "import sys; sys.exit(0 if $mean > 24 else 1)" || fail "$f.png looks black (mean $mean)"
  done
  # The first final frame is the one `brickray render` makes of the default view, bit for bit.
  "$brickray" render --volume gen:vessels:64 --size 320x240 --out "$out/render.png" >/dev/null &&
    cmp -s "$out/render.png" "$out/a.png" || fail "a.png differs from brickray render's image of the same view"
  diff=$(pngstat "$out/a.png" "$out/b.png")
  "$python" -c "import sys; sys.exit(0 if $diff > 0.05 else 1)" || fail "a.png and b.png barely differ ($diff)"
  diff=$(pngstat "$out/b.png" "$out/window.png")
  "$python" -c "import sys; sys.exit(0 if $diff > 0.05 else 1)" || fail "the window screenshot shows no panel ($diff)"
fi

# Open, orbit, edit the transfer function, wait for a final frame, screenshot, with the panel
# hidden: the image is `brickray render`'s of the same camera (orbit 30+70, 20+15 at the default
# distance) and transfer function, bit for bit.
printf '%s\n' '{"actions":[{"orbit":[70,15]},{"tf":"ramp:0.3:0.9"},{"wait":"final"},{"screenshot":"'"$out/c.png"'"}]}' \
  > "$out/edit.json"
view gen:vessels:64 --size 320x240 --no-ui --script "$out/edit.json" >/dev/null || fail "--no-ui scripted view"
"$brickray" render --volume gen:vessels:64 --size 320x240 --orbit 100,35,2.5 --tf ramp:0.3:0.9 \
  --out "$out/c_render.png" >/dev/null || fail "render of the edited view"
cmp -s "$out/c.png" "$out/c_render.png" || fail "the edited view differs from render --orbit 100,35,2.5 --tf ramp:0.3:0.9"

# A .brk file streams under a small budget: the final frame (nothing left to stream in) is the
# all-resident render of the same view, within hardware filtering (bricks land in other slots).
"$brickray" brick gen:vessels:64 "$out/v.brk" --brick-size 16 --quiet || fail "brick for the streamed view"
printf '%s\n' '{"actions":[{"wait":"final"},{"screenshot":"'"$out/s.png"'"}]}' > "$out/stream.json"
view "$out/v.brk" --gpu-budget 4 --size 320x240 --script "$out/stream.json" >/dev/null ||
  fail "streamed view exited non-zero"
if [ -s "$out/s.png" ]; then
  "$brickray" render --volume "$out/v.brk" --size 320x240 --out "$out/s_render.png" >/dev/null
  diff=$(pngstat "$out/s.png" "$out/s_render.png")
  # Filtering moves a few channels by 1/255 at most; a wrong level or a missing brick moves many.
  "$python" -c "import sys; sys.exit(0 if $diff < 0.002 else 1)" ||
    fail "the streamed final frame differs from the all-resident render ($diff of bytes)"
else
  fail "the streamed view wrote no screenshot"
fi

# A budget the view's bricks cannot fit: "wait final" still returns, once the view has converged
# coarser, and says so (it used to wait forever: coarse and full frames evicted each other).
"$brickray" brick gen:vessels:128 "$out/tight.brk" --brick-size 16 --quiet || fail "brick for the tight view"
printf '%s\n' '{"actions":[{"wait":"final"},{"screenshot":"'"$out/tight.png"'"}]}' > "$out/tight.json"
said=$(view "$out/tight.brk" --gpu-budget 2 --size 320x240 --script "$out/tight.json" 2>&1 >/dev/null) ||
  fail "the tight view exited non-zero: $said"
printf '%s' "$said" | grep -q "view converged coarser (budget: .* level(s) coarser)" ||
  fail "the tight view did not say it converged coarser: $said"
[ -s "$out/tight.png" ] || fail "the tight view wrote no screenshot"
if [ -s "$out/tight.png" ]; then
  read -r w h mean <<<"$(pngstat "$out/tight.png")"
  "$python" -c "import sys; sys.exit(0 if $mean > 24 else 1)" || fail "the tight view's screenshot looks black (mean $mean)"
fi

# Bad scripts: non-zero exit, one line naming the file and the action.
expect_error() {  # expect_error PATTERN JSON
  local pattern="$1" err status
  printf '%s\n' "$2" > "$out/bad.json"
  err=$(view gen:vessels:32 --size 64x64 --script "$out/bad.json" 2>&1 >/dev/null); status=$?
  # Drop what a wait said before the error, and xvfb-run's own cleanup complaint (a race in its
  # removal of the auth directory; it is the harness speaking, not brickray).
  err=$(printf '%s\n' "$err" | grep -v -e '^brickray: view final$' \
    -e '^xvfb-run: error: problem while cleaning up temporary directory$')
  [ $status -ne 0 ] || fail "script '$2' exited 0"
  [ "$(printf '%s\n' "$err" | wc -l)" -eq 1 ] || fail "script '$2' printed more than one line: $err"
  printf '%s' "$err" | grep -q -- "$pattern" || fail "script '$2': error '$err' lacks '$pattern'"
}
expect_error "bad.json: action 1: \"orbit\": expected \[number, number\]" '{"actions":[{"zoom":1.2},{"orbit":"left"}]}'
expect_error "bad.json: action 0: unknown key \"spin\"" '{"actions":[{"spin":3}]}'
expect_error "bad.json: action 2: .*transfer function" '{"actions":[{"wait":1},{"zoom":2},{"tf":"wobble"}]}'
expect_error "bad.json: action 1: .*no/such/dir" '{"actions":[{"wait":"final"},{"screenshot":"/no/such/dir/x.png"}]}'
expect_error "bad.json: .*JSON" '{"actions":['

[ $failures -eq 0 ] && echo "view: all checks passed"
exit $((failures > 0))
