#!/usr/bin/env bash
# The main job end to end on a simulated scene: simulate -> build -> serve -> ask -> boxes, paths and PNGs.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$PWD/.venv/bin:$PATH"
OUT=${DEMO_DIR:-demo_out}
SCENE=${DEMO_SCENE:-office}
FRAMES=${DEMO_FRAMES:-300}          # the simulated loop
BUILD_FRAMES=${DEMO_BUILD_FRAMES:-150}  # the demo maps its first half (about 4 minutes on 2 cores)
PORT=${DEMO_PORT:-7461}
ENDPOINT="tcp/127.0.0.1:$PORT"
mkdir -p "$OUT"

echo "== 1. simulate the '$SCENE' scene ($FRAMES frames, 160x120)"
mapper simulate --scene "$SCENE" --frames "$FRAMES" --out "$OUT/$SCENE.mcap"
mapper info "$OUT/$SCENE.mcap"

echo "== 2. build the map (SLAM + objects)"
mapper build "$OUT/$SCENE.mcap" --out "$OUT/$SCENE.map" --preset fast --max-frames "$BUILD_FRAMES"
mapstore inspect "$OUT/$SCENE.map"
mapstore objects "$OUT/$SCENE.map"
mapstore verify "$OUT/$SCENE.map"
mapstore render "$OUT/$SCENE.map" --top-down --out "$OUT/$SCENE-top-down.png"

echo "== 3. serve it on zenoh ($ENDPOINT) and ask"
queryd serve "$OUT/$SCENE.map" --key "goslam/$SCENE" --listen "$ENDPOINT" > "$OUT/queryd.log" 2>&1 &
DAEMON=$!
trap 'kill -TERM $DAEMON 2>/dev/null || true; wait $DAEMON 2>/dev/null || true' EXIT
for _ in $(seq 1 120); do
  grep -q "ready" "$OUT/queryd.log" 2>/dev/null && break
  kill -0 $DAEMON 2>/dev/null || { cat "$OUT/queryd.log"; exit 1; }
  sleep 0.5
done
queryd ask "swivel chair" --key "goslam/$SCENE" --connect "$ENDPOINT" --png "$OUT/ask-swivel-chair.png" --map "$OUT/$SCENE.map"
queryd ask "computer screen" --key "goslam/$SCENE" --connect "$ENDPOINT" --png "$OUT/ask-computer-screen.png" --map "$OUT/$SCENE.map"

mapstore render "$OUT/$SCENE.map" --top-down --highlight "office chair" --out "$OUT/$SCENE-chairs.png"
echo "pictures: $OUT/$SCENE-top-down.png $OUT/$SCENE-chairs.png $OUT/ask-swivel-chair.png $OUT/ask-computer-screen.png"
echo "score a full map against the ground truth: queryd eval MAP --log LOG --queries queryd/queries/$SCENE.json"
