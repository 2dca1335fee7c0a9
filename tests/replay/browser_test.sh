#!/usr/bin/env bash
# The replay page in a real browser: simulates CASE with --replay, loads RUN/replay.html from disk
# in headless Chromium (software WebGL), and checks the page's own state (which it writes into its
# DOM and logs on the console; read from Chromium's log):
# no errors, WebGL up, every frame of the model drawn at t = 0 and at the end, as many rows as
# frames.csv, the end time of frames.csv. The expected numbers come from frames.json and
# frames.csv. Saves a screenshot (OUT_DIR/replay.png) and checks that it shows something.
# usage: browser_test.sh ROBOMILL PYTHON CASE OUT_DIR
set -euo pipefail
robomill=$1 python=$2 case=$3 out=$4
browser=$(command -v chromium || command -v chromium-browser || true)
[ -n "$browser" ] || { echo "FAIL: no chromium (tools/install-deps.sh installs Debian's chromium)"; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$out"
"$robomill" simulate "$case" --out "$work/run" --replay --quiet
page="$work/run/replay.html"
[ -s "$page" ] || { echo "FAIL: no $page"; exit 1; }
grep -q 'src="http\|src="//\|href="http' "$page" && { echo "FAIL: the page loads something from the network"; exit 1; }
# Root (CI) needs --no-sandbox; a fresh profile each time; software GL (SwiftShader through ANGLE).
flags=(--headless --user-data-dir="$work/profile" --use-angle=swiftshader --enable-unsafe-swiftshader
       --no-first-run --disable-extensions --disable-background-networking --disable-dev-shm-usage
       --enable-logging=stderr --v=0 --window-size=1280,800)
[ "$(id -u)" -ne 0 ] || flags+=(--no-sandbox)
export DBUS_SESSION_BUS_ADDRESS=disabled:
# One load: the screenshot, and the page's state in the console log (the same JSON the page
# writes into its <pre id="state"> element).
timeout 120 "$browser" "${flags[@]}" --screenshot="$out/replay.png" "file://$page#end-tool" > /dev/null 2> "$work/browser.log" || {
  echo "FAIL: chromium --screenshot failed"; tail -20 "$work/browser.log"; exit 1; }
cp "$page" "$out/replay.html"
"$python" - "$work/run" "$work/browser.log" "$out/replay.png" <<'PY'
import csv, html, json, re, sys
run, log, png = sys.argv[1:4]
lines = open(log, errors="replace").read().splitlines()
states = [l for l in lines if "replay-state " in l]
assert len(states) == 1, "the page logged %d states (Chromium's log: %s)" % (len(states), lines[-5:])
# the CONSOLE line: ...:INFO:CONSOLE:N] "replay-state {...}", source: file:///... (N)
m = re.search(r'"replay-state (.*)", source:', states[0])
assert m, states[0]
state = json.loads(m.group(1).replace('\\"', '"'))
frames = json.load(open(run + "/frames.json"))["frames"]
with open(run + "/frames.csv") as f:
    rows = list(csv.reader(f))[1:]
expected_frames, expected_rows, end_time = len(frames), len(rows), float(rows[-1][0])
problems = []
if not state.get("ready"): problems.append("page not ready")
if state.get("errors"): problems.append("page errors: %s" % state["errors"])
if not state.get("webgl"): problems.append("no WebGL context")
for when in ("t0", "end"):
    got = state.get(when, {}).get("frames_drawn")
    if got != expected_frames: problems.append("%s: %s frames drawn, the model has %d" % (when, got, expected_frames))
if state.get("frames_in_model") != expected_frames: problems.append("frames_in_model %s != %d" % (state.get("frames_in_model"), expected_frames))
if state.get("source_rows") != expected_rows: problems.append("source_rows %s != %d rows of frames.csv" % (state.get("source_rows"), expected_rows))
if abs(state.get("end", {}).get("time", -1) - end_time) > 1e-9: problems.append("end time %s != %g" % (state.get("end"), end_time))
if abs(state.get("t0", {}).get("time", -1) - float(rows[0][0])) > 1e-12: problems.append("t0 time %s" % state.get("t0"))
# the surface grows: the tool starts outside the workpiece, so nothing is machined at t = 0; at
# the end every machined segment of surface.csv is shown
end = state.get("end", {})
if state.get("t0", {}).get("surface_segments") != 0: problems.append("machined surface at t = 0: %s" % state.get("t0"))
if not (end.get("surface_segments", 0) > 0 and end.get("surface_segments") == end.get("surface_total")):
    problems.append("the machined surface at the end: %s" % end)
# the deformation scale (a flexible model): rigid at 0, the tool point moved at 10
if any(f.get("rest_length", 0) > 0 for f in frames):
    sc = state.get("scale_check", {})
    if not sc.get("rigid_deviation", 1) < 1e-9: problems.append("scale 0 leaves the beams deformed: %s" % sc)
    if not sc.get("tool_shift_at_10", 0) > 0: problems.append("scale 10 does not move the tool point: %s" % sc)
bad = [l for l in lines if (":CONSOLE" in l or "Uncaught" in l) and "replay-state " not in l]
if bad: problems.append("console output: %s" % bad[:5])
import matplotlib.image
img = matplotlib.image.imread(png)
if img.shape[0] < 100 or img.shape[1] < 100: problems.append("screenshot %s" % (img.shape,))
elif float(img[..., :3].std()) < 0.01: problems.append("screenshot is blank")
print(json.dumps(state))
if problems:
    print("FAIL:\n  " + "\n  ".join(problems)); sys.exit(1)
print("replay page: %d frames drawn at t = 0 and at t = %g s, %d rows, no errors; screenshot %s" % (expected_frames, end_time, expected_rows, png))
PY
