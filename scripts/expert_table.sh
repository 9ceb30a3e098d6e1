#!/usr/bin/env bash
# Regenerates the expert-vs-autopilot table of docs/agents.md: both agents on the same
# route sets (the Bench2Drive routes of the six CARLA towns, and generated long routes on a
# generated town and on Town02 / Town10HD), same seeds, LB2.0 criteria. Prints markdown.
#
# Usage: scripts/expert_table.sh [OUT_DIR]   (run from the repository root; needs
# ../shared/data; builds the release CLI unless PRIBOOT_BIN names one)
set -euo pipefail
OUT=${1:-target/expert_table}
DATA=../shared/data
mkdir -p "$OUT/maps"
# PRIBOOT_BIN: an already built CLI (skips the build).
if [ -z "${PRIBOOT_BIN:-}" ]; then
    cargo build --release -q -p priboot-cli
fi
BIN=${PRIBOOT_BIN:-${CARGO_TARGET_DIR:-target}/release/priboot}

# Generated long routes: a generated 1.5 km town (seed 7) and two CARLA towns.
"$BIN" map generate --size 1.5km --seed 7 -o "$OUT/maps/Gen7.xodr" >/dev/null
cp "$DATA/maps/Town02.xodr" "$DATA/maps/Town10HD.xodr" "$OUT/maps/"
"$BIN" routes generate --map "$OUT/maps/Gen7.xodr" --count 4 --length 2km --seed 11 \
    --first-id 0 -o "$OUT/gen7.xml" >/dev/null
"$BIN" routes generate --map "$OUT/maps/Town02.xodr" --count 2 --length 1500m --seed 12 \
    --first-id 100 -o "$OUT/town02.xml" >/dev/null
"$BIN" routes generate --map "$OUT/maps/Town10HD.xodr" --count 2 --length 1500m --seed 13 \
    --first-id 200 -o "$OUT/town10.xml" >/dev/null

run() { # agent, routes, maps, name
    "$BIN" eval --routes "$2" --maps "$3" --agent "$1" -o "$OUT/$4_$1.json" \
        --skip-missing-maps --jobs 2 >/dev/null 2>&1
}
for agent in autopilot expert; do
    run "$agent" "$DATA/routes/bench2drive220.xml" "$DATA/maps" b2d
    run "$agent" "$OUT/gen7.xml" "$OUT/maps" gen7
    run "$agent" "$OUT/town02.xml" "$OUT/maps" town02
    run "$agent" "$OUT/town10.xml" "$OUT/maps" town10
done

python3 - "$OUT" <<'PY'
import json, sys
out = sys.argv[1]
sets = [("b2d", "Bench2Drive, 6 towns"), ("gen7", "generated town, 4 x 2 km"),
        ("town02", "Town02, 2 x 1.5 km"), ("town10", "Town10HD, 2 x 1.5 km")]
keys = ["collisions_pedestrian", "collisions_vehicle", "collisions_layout", "red_light",
        "stop_infraction", "outside_route_lanes", "vehicle_blocked", "min_speed_infractions"]
print("| routes | agent | n | km | DS | RC | IP | C.P | C.V | C.L | R.L | Stop | O.R | Block | M.S |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for key, name in sets:
    for agent in ["autopilot", "expert"]:
        d = json.load(open(f"{out}/{key}_{agent}.json"))["_checkpoint"]
        g = d["global_record"]
        s, i = g["scores_mean"], g["infractions"]
        n = len(d["records"])
        km = g["meta"]["total_length"] / 1000.0
        cells = [f"{s['score_composed']:.2f}", f"{s['score_route']:.2f}", f"{s['score_penalty']:.3f}"]
        cells += [f"{i[k]:.2f}" for k in keys]
        print(f"| {name} | {agent} | {n} | {km:.1f} | " + " | ".join(cells) + " |")
print()
print("Infractions per km, as the Leaderboard's global record writes them.")
PY
