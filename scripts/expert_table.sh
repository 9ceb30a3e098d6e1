#!/usr/bin/env bash
# Regenerates the expert-vs-autopilot table of docs/agents.md on issue #7's validation
# routes: the Bench2Drive routes of the six CARLA towns, and generated long routes (5 km,
# LB2.0 scenarios placed along them, as in the dataset) on the towns the dataset holds out:
# Town07, Town10HD and a generated 2 km town of seed 2 (the dataset's is seed 1). Both
# agents drive the same routes in the same seeded worlds, LB2.0 criteria. Prints markdown:
# the per-set table, then DS ratio expert / autopilot and RC per set.
#
# Usage: scripts/expert_table.sh [OUT_DIR]   (run from the repository root; needs
# ../shared/data; builds the release CLI unless PRIBOOT_BIN names one; PER_TOWN changes the
# generated routes per held-out town, default 4)
set -euo pipefail
OUT=${1:-target/expert_table}
DATA=../shared/data
PER_TOWN=${PER_TOWN:-4}
mkdir -p "$OUT/maps"
# PRIBOOT_BIN: an already built CLI (skips the build).
if [ -z "${PRIBOOT_BIN:-}" ]; then
    cargo build --release -q -p priboot-cli
fi
BIN=${PRIBOOT_BIN:-${CARGO_TARGET_DIR:-target}/release/priboot}

# Held-out towns: the dataset (scripts/collect_dataset.sh) trains on Town01, Town02,
# Town04, Town06 and the generated town of seed 1.
"$BIN" map generate --size 2km --seed 2 -o "$OUT/maps/Gen2.xodr" >/dev/null
cp "$DATA/maps/Town07.xodr" "$DATA/maps/Town10HD.xodr" "$OUT/maps/"
gen() { # town, first id, file
    "$BIN" routes generate --map "$OUT/maps/$1.xodr" --count "$PER_TOWN" --length 5km \
        --seed 7 --scenarios --first-id "$2" -o "$OUT/$3.xml" >/dev/null
}
gen Town07 100 town07
gen Town10HD 200 town10
gen Gen2 300 gen2

run() { # agent, routes, maps, name
    "$BIN" eval --routes "$2" --maps "$3" --agent "$1" -o "$OUT/$4_$1.json" \
        --skip-missing-maps --jobs 2 >/dev/null 2>&1
}
for agent in autopilot expert; do
    run "$agent" "$DATA/routes/bench2drive220.xml" "$DATA/maps" b2d
    run "$agent" "$OUT/town07.xml" "$OUT/maps" town07
    run "$agent" "$OUT/town10.xml" "$OUT/maps" town10
    run "$agent" "$OUT/gen2.xml" "$OUT/maps" gen2
done

python3 - "$OUT" "$PER_TOWN" <<'PY'
import json, sys
out, n = sys.argv[1], sys.argv[2]
sets = [("b2d", "Bench2Drive, 6 towns"), ("town07", f"Town07, {n} x 5 km"),
        ("town10", f"Town10HD, {n} x 5 km"), ("gen2", f"generated town (seed 2), {n} x 5 km")]
keys = ["collisions_pedestrian", "collisions_vehicle", "collisions_layout", "red_light",
        "stop_infraction", "outside_route_lanes", "scenario_timeouts", "vehicle_blocked",
        "min_speed_infractions"]
print("| routes | agent | n | km | DS | RC | IP | C.P | C.V | C.L | R.L | Stop | O.R | S.T | Block | M.S |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
ds = {}
for key, name in sets:
    for agent in ["autopilot", "expert"]:
        d = json.load(open(f"{out}/{key}_{agent}.json"))["_checkpoint"]
        g = d["global_record"]
        s, i = g["scores_mean"], g["infractions"]
        ds[(key, agent)] = (s["score_composed"], s["score_route"])
        km = g["meta"]["total_length"] / 1000.0
        cells = [f"{s['score_composed']:.2f}", f"{s['score_route']:.2f}", f"{s['score_penalty']:.3f}"]
        cells += [f"{i[k]:.2f}" for k in keys]
        print(f"| {name} | {agent} | {len(d['records'])} | {km:.1f} | " + " | ".join(cells) + " |")
print()
print("Infractions per km, as the Leaderboard's global record writes them.")
print()
print("| routes | DS autopilot | DS expert | expert / autopilot | 5x met | RC expert | RC >= 85 met |")
print("|---|---|---|---|---|---|---|")
for key, name in sets:
    (a, _), (e, rc) = ds[(key, "autopilot")], ds[(key, "expert")]
    ratio = e / a if a > 0 else float("inf")
    print(f"| {name} | {a:.2f} | {e:.2f} | {ratio:.2f}x | {'yes' if ratio >= 5 else 'no'} "
          f"| {rc:.2f} | {'yes' if rc >= 85 else 'no'} |")
PY
