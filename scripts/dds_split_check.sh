#!/usr/bin/env bash
# The paper graph split over two processes (graphs/wrist_dds.yaml -> DDS ->
# graphs/paper.yaml --input dds:/camera) against the same graph in one, on
# every scene of the paper suite (configs/scenes, configs/scenes/sweeps, the
# suite's seed 2): prints per scene the frames of each run and how many
# differ (every field but latency_ms; stamps to 1 ns). Over loopback only.
#
#   bash scripts/dds_split_check.sh [SCENE.yaml...]     # after scripts/setup.sh
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
G=${GRASPFLOW_CLI:-$root/build/apps/graspflow}
work=$(mktemp -d -t graspflow_split.XXXXXX)
trap 'rm -rf "$work"' EXIT
export CYCLONEDDS_URI="file://$root/configs/dds/loopback.xml"
scenes=("$@")
[ ${#scenes[@]} -gt 0 ] || scenes=(configs/scenes/*.yaml configs/scenes/sweeps/*.yaml)
domain=$((100 + $$ % 100))
failed=0
for sc in "${scenes[@]}"; do
  sc=$(readlink -f "$sc")
  name=$(basename "$sc" .yaml)
  domain=$((domain + 1))
  cam=$(grep -m1 '^camera:' "$sc" | sed 's/camera: *//; s/ *#.*//' || true)
  camf=$(cd "$(dirname "$sc")" && readlink -f "${cam:-$root/configs/cameras/camboard_nano.yaml}")
  "$G" --log-level error run graphs/paper.yaml --set source.scene="$sc" --set source.seed=2 \
    --set overlay.enabled=false --output "$work/one.jsonl" > /dev/null
  "$G" --log-level error run graphs/wrist_dds.yaml --set source.scene="$sc" --set source.seed=2 \
    --set out.domain=$domain > "$work/wrist.log" 2>&1 &
  wrist=$!
  "$G" --log-level error run graphs/paper.yaml --input dds:/camera --set source.domain=$domain \
    --set source.camera="$camf" --set source.timeout_s=60 --set overlay.enabled=false \
    --output "$work/two.jsonl" > /dev/null
  wait $wrist
  /usr/bin/env python3 - "$work/one.jsonl" "$work/two.jsonl" "$name" <<'PY' || failed=1
import json, sys
a = [json.loads(l) for l in open(sys.argv[1])]
b = [json.loads(l) for l in open(sys.argv[2])]
diff = 0
for x, y in zip(a, b):
    stamps = abs(x.pop("stamp") - y.pop("stamp")) <= 1e-9
    x.pop("latency_ms"); y.pop("latency_ms")
    diff += not (stamps and x == y)
print(f"{sys.argv[3]:16s} frames {len(a)} / {len(b)}, differing {diff}")
sys.exit(0 if diff == 0 and len(a) == len(b) else 1)
PY
done
exit $failed
