#!/bin/sh
# The plan's cost estimate of each unit against its measured time: copies
# an example project (scenes/<name>) to a temporary folder, sets the
# products' backend to the CPU, runs `daylight plan --json` and then
# `daylight run --json` (nothing cached), and prints a markdown table of
# estimate and measurement per unit. Usage:
#   tools/unit-costs.sh office|demo-room [DAYLIGHT_BINARY]
set -eu
name=$1
bin=${2:-target/release/daylight}
root=$(cd "$(dirname "$0")/.." && pwd)
bin=$(cd "$(dirname "$bin")" && pwd)/$(basename "$bin")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/scenes"
cp -r "$root/scenes/$name" "$root/scenes/weather" "$tmp/scenes/"
cfg=$tmp/scenes/$name/daylight.toml
sed -i 's/^backend = "auto"/backend = "cpu"/' "$cfg"
"$bin" plan --json "$cfg" > "$tmp/plan.json"
"$bin" run --json "$cfg" > "$tmp/run.json"
python3 - "$tmp/plan.json" "$tmp/run.json" <<'PY'
import json, sys
plan = json.load(open(sys.argv[1]))
run = {s["key"]: s["seconds"] for s in json.load(open(sys.argv[2]))["stages"]}
print("| unit | kind | estimate s | measured s | ratio |")
print("|---|---|---:|---:|---:|")
te = tm = 0.0
for u in plan["units"]:
    m = run.get(u["key"])
    if m is None:
        continue
    te += u["cost_s"]; tm += m
    print(f"| {u['description'][:48]} | {u['kind']} | {u['cost_s']:.2f} | {m:.2f} | {u['cost_s'] / max(m, 1e-3):.2f} |")
print(f"| total | | {te:.2f} | {tm:.2f} | {te / max(tm, 1e-3):.2f} |")
PY
