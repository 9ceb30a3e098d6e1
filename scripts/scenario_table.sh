#!/usr/bin/env bash
# Regenerates the per-scenario-type tables of docs/scenarios.md (between the
# `<!-- tables:begin -->` and `<!-- tables:end -->` markers) with `priboot eval
# --scenario-table`: the autopilot and the expert on
#   1. the Bench2Drive routes of the six CARLA towns we have (35 routes, one scenario each),
#   2. generated LB2.0-style long routes with scenarios: 2 routes x 5 km on each of Town01,
#      Town02, Town04, Town06 and a generated 2 km town (seed 1);
#   3. ParkingExit (no route file of our towns has one, and the generator does not place it):
#      one hand-made 300 m Town04 route starting on the highway shoulder, 5 repetitions.
# LB2.0 criteria, world seed 0, 2 jobs. Also writes each run's per-route table and the list
# of scenarios that did not act (with why) to OUT_DIR.
#
# Usage: scripts/scenario_table.sh [OUT_DIR]   (from the repository root; needs
# ../shared/data; builds the release CLI unless PRIBOOT_BIN names one)
set -euo pipefail
OUT=${1:-target/scenario_table}
DATA=../shared/data
DOC=docs/scenarios.md
mkdir -p "$OUT/maps"
if [ -z "${PRIBOOT_BIN:-}" ]; then
    cargo build --release -q -p priboot-cli
fi
BIN=${PRIBOOT_BIN:-${CARGO_TARGET_DIR:-target}/release/priboot}

# Generated long routes, one file (route ids 0,1 / 10,11 / ... per town).
"$BIN" map generate --size 2km --seed 1 -o "$OUT/maps/GenTown.xodr" >/dev/null
k=0
for t in Town01 Town02 Town04 Town06 GenTown; do
    [ "$t" = GenTown ] || cp "$DATA/maps/$t.xodr" "$OUT/maps/"
    "$BIN" routes generate --map "$OUT/maps/$t.xodr" --count 2 --length 5km --scenarios \
        --seed 1 --first-id $((k * 10)) -o "$OUT/gen_$t.xml" >/dev/null
    k=$((k + 1))
done
{
    echo "<?xml version='1.0' encoding='utf-8'?>"
    echo "<routes>"
    for t in Town01 Town02 Town04 Town06 GenTown; do
        sed -e '/<?xml/d' -e '/<routes>/d' -e '/<\/routes>/d' "$OUT/gen_$t.xml"
    done
    echo "</routes>"
} >"$OUT/generated.xml"

# ParkingExit: the ego starts on the shoulder of Town04's road 40 lane -4 (10 m past
# (-150, 5.8)), the route follows the highway 300 m west.
cat >"$OUT/parking_exit_town04.xml" <<'XML'
<?xml version='1.0' encoding='utf-8'?>
<routes>
   <route id="0" town="Town04">
      <waypoints>
         <position x="-160.0" y="5.73" z="0.0" />
         <position x="-466.0" y="16.51" z="0.0" />
      </waypoints>
      <scenarios>
         <scenario name="ParkingExit_1" type="ParkingExit">
            <trigger_point x="-160.0" y="5.73" yaw="-179.9" z="0.0" />
         </scenario>
      </scenarios>
   </route>
</routes>
XML

run() { # agent, routes, maps, name [extra eval args]
    "$BIN" eval --routes "$2" --maps "$3" --agent "$1" -o "$OUT/$4_$1.json" \
        --scenario-table "$OUT/$4_$1.md" --skip-missing-maps --jobs 2 "${@:5}" \
        2>&1 | grep -v '^left out' >"$OUT/$4_$1.log"
}
for agent in autopilot expert; do
    run "$agent" "$DATA/routes/bench2drive220.xml" "$DATA/maps" b2d
    run "$agent" "$OUT/generated.xml" "$OUT/maps" gen
    run "$agent" "$OUT/parking_exit_town04.xml" "$DATA/maps" pexit --repetitions 5
done

tables="$OUT/tables.md"
{
    for agent in autopilot expert; do
        echo "### \`$agent\`, Bench2Drive routes of Town01/02/04/06/07/10HD"
        echo
        tail -n +3 "$OUT/b2d_$agent.md"
        echo
        echo "### \`$agent\`, generated long routes (2 x 5 km on Town01, Town02, Town04, Town06, GenTown)"
        echo
        tail -n +3 "$OUT/gen_$agent.md"
        echo
        echo "### \`$agent\`, ParkingExit on Town04 (hand-made route, 5 repetitions)"
        echo
        tail -n +3 "$OUT/pexit_$agent.md"
        echo
        echo "Route scores (\`$agent\`): Bench2Drive $(grep -A2 '^ *DS' "$OUT/b2d_$agent.log" | tail -1 | awk '{printf "DS %.1f, RC %.1f", $2, $4}'); generated $(grep -A2 '^ *DS' "$OUT/gen_$agent.log" | tail -1 | awk '{printf "DS %.1f, RC %.1f", $2, $4}'); set-up errors on the generated routes: $(grep -c 'setup failed' "$OUT/gen_$agent.log" || true)."
        echo
    done
} >"$tables"

python3 - "$DOC" "$tables" <<'PY'
import sys
doc, tables = sys.argv[1], open(sys.argv[2]).read()
text = open(doc).read()
a, b = "<!-- tables:begin -->", "<!-- tables:end -->"
i, j = text.index(a) + len(a), text.index(b)
open(doc, "w").write(text[:i] + "\n" + tables + text[j:])
PY
echo "updated $DOC (runs in $OUT)"
