#!/usr/bin/env bash
# The demonstration dataset of issue #7 in one go: 30 generated long routes (6 x 5 km on each
# training town: Town01, Town02, Town04, Town06 and a generated town; 30, not 20, so that the
# distance actually driven, not just planned, can pass 100 km), LB2.0 scenarios placed
# along them, driven by the privileged `expert` with `priboot collect` (one .pdl per route),
# then summarised with `priboot dataset info`. Validation towns (Town07, Town10HD) are left out.
#
# Usage: scripts/collect_dataset.sh [OUT_DIR]   (from the repository root; needs
# ../shared/data/maps; PRIBOOT_BIN names an already built CLI, else it is built; PER_TOWN
# changes the routes per town, default 6)
set -euo pipefail
OUT=${1:-target/dataset}
DATA=../shared/data
mkdir -p "$OUT/maps" "$OUT/routes"
if [ -z "${PRIBOOT_BIN:-}" ]; then
    cargo build --release -q -p priboot-cli
fi
BIN=${PRIBOOT_BIN:-${CARGO_TARGET_DIR:-target}/release/priboot}

"$BIN" map generate --size 2km --seed 1 -o "$OUT/maps/Generated.xodr" >/dev/null
PER_TOWN=${PER_TOWN:-6}
id=0
files=()
for town in Town01 Town02 Town04 Town06 Generated; do
    [ "$town" = Generated ] || cp "$DATA/maps/$town.xodr" "$OUT/maps/"
    "$BIN" routes generate --map "$OUT/maps/$town.xodr" --count "$PER_TOWN" --length 5km --seed 7 \
        --scenarios --first-id "$id" -o "$OUT/routes/$town.xml"
    files+=("$OUT/routes/$town.xml")
    id=$((id + PER_TOWN))
done
"$BIN" routes merge "${files[@]}" -o "$OUT/routes/train.xml"
start=$(date +%s)
"$BIN" collect --routes "$OUT/routes/train.xml" --maps "$OUT/maps" --agent expert \
    -o "$OUT/logs" --jobs 2
echo "collect took $(( $(date +%s) - start )) s wall"
du -sh "$OUT/logs"
"$BIN" dataset info "$OUT/logs"
