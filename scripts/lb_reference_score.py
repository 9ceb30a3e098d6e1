#!/usr/bin/env python3
"""A plain-Python scorer with the Leaderboard 2.0 statistics manager's formulas.

The timing reference for `cargo bench -p priboot-scoring`: it does what the Leaderboard's
Python does with a results file (json.load, per-route penalty from the infraction lists,
global means / std devs / per-km rates) so both can be timed on the same file.
Usage: lb_reference_score.py RESULTS.json [--repeat N]   (prints seconds per run, best of N)
"""
import json
import math
import sys
import time

COEFF = {"collisions_pedestrian": 0.5, "collisions_vehicle": 0.6, "collisions_layout": 0.65,
         "red_light": 0.7, "stop_infraction": 0.8, "scenario_timeouts": 0.7,
         "yield_emergency_vehicle_infractions": 0.7}


def score(path):
    with open(path) as f:
        data = json.load(f)
    records = data["_checkpoint"]["records"]
    n = data["_checkpoint"].get("progress", [0, len(records)])[1]
    totals = {"score_composed": 0.0, "score_route": 0.0, "score_penalty": 0.0}
    km = 0.0
    counts = {}
    for r in records:
        ip = 1.0
        for key, msgs in r["infractions"].items():
            counts[key] = counts.get(key, 0) + len(msgs)
            for m in msgs:
                if key in COEFF:
                    ip *= COEFF[key]
                elif key == "min_speed_infractions":
                    p = float(m.split(" ")[3][:-1])
                    ip *= 1 - 0.3 * (1 - p / 100)
                elif key == "outside_route_lanes":
                    p = float(m.split(" ")[10][1:-1])
                    ip *= 1 - p / 100
        rc = r["scores"]["score_route"]
        totals["score_route"] += rc
        totals["score_penalty"] += round(ip, 6)
        totals["score_composed"] += round(max(rc * ip, 0), 6)
        km += r["meta"]["route_length"] / 1000 * rc / 100
    means = {k: round(v / n, 6) for k, v in totals.items()}
    km = max(km, 0.001)
    std = {}
    for k in totals:
        ss = sum((r["scores"][k] - means[k]) ** 2 for r in records)
        std[k] = round(math.sqrt(ss / (n - 1)), 3) if n > 1 else 0.0
    rates = {k: round(c / km, 3) for k, c in counts.items()}
    return means, std, rates


def main():
    path = sys.argv[1]
    repeat = int(sys.argv[sys.argv.index("--repeat") + 1]) if "--repeat" in sys.argv else 3
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        score(path)
        best = min(best, time.perf_counter() - t0)
    print(f"{best:.6f}")


if __name__ == "__main__":
    main()
