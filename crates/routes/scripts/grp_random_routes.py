#!/usr/bin/env python3
"""Long random routes planned on CARLA's own map code, as a reference for the Rust planner.

For a town, draws seeded random keypoint lists (3-5 lane-centre points from
generate_waypoints(2.0), 1 m or more from lane ends, consecutive ones 60-400 m apart), plans each with the planner of
grp_reference.py (GlobalRoutePlanner behaviour, fresh planner per route) and writes
<out>/<Town>_grp_routes.csv: one row per keypoint (kind=kp) and per dense point (kind=pt).
Routes whose keypoints are not connected are skipped.

usage: grp_random_routes.py <Town.xodr> <out_dir> [n_routes=20] [seed=7]
"""
import math
import os
import random
import sys

import carla

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from grp_reference import Planner  # noqa: E402


def interior(w):
    """Outside junctions and at least 1 m from both lane ends: route keypoints are not placed
    exactly where lanes meet (there several lanes pass through the same point)."""
    if w.is_junction:
        return False
    key = (w.road_id, w.section_id, w.lane_id)
    ahead, behind = w.next(1.0), w.previous(1.0)
    return (len(ahead) == 1 and len(behind) == 1
            and (ahead[0].road_id, ahead[0].section_id, ahead[0].lane_id) == key
            and (behind[0].road_id, behind[0].section_id, behind[0].lane_id) == key)


def main():
    xodr, out = sys.argv[1], sys.argv[2]
    n = int(sys.argv[3]) if len(sys.argv) > 3 else 20
    rng = random.Random(int(sys.argv[4]) if len(sys.argv) > 4 else 7)
    town = os.path.splitext(os.path.basename(xodr))[0]
    cmap = carla.Map(town, open(xodr).read())
    pool = [w.transform.location for w in cmap.generate_waypoints(2.0) if interior(w)]
    rows = ["route,kind,x,y,z,road_id,section_id,lane_id,s,option"]
    made = tries = 0
    while made < n and tries < 50 * n:
        tries += 1
        k = rng.randint(3, 5)
        kps = [rng.choice(pool)]
        while len(kps) < k:
            c = rng.choice(pool)
            if 60.0 <= c.distance(kps[-1]) <= 400.0:
                kps.append(c)
        planner = Planner(cmap)
        try:
            dense = []
            for a, b in zip(kps, kps[1:]):
                dense += planner.trace(a, b)
        except Exception:  # unconnected keypoints: the planner finds no path
            continue
        for p in kps:
            rows.append(f"{made},kp,{p.x:.6f},{p.y:.6f},{p.z:.6f},,,,,")
        for w, o in dense:
            l = w.transform.location
            rows.append(f"{made},pt,{l.x:.6f},{l.y:.6f},{l.z:.6f},{w.road_id},{w.section_id},{w.lane_id},{w.s:.6f},{o}")
        made += 1
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, f"{town}_grp_routes.csv"), "w") as fh:
        fh.write("\n".join(rows) + "\n")
    print(f"{town}: {made} routes ({tries} draws)")


if __name__ == "__main__":
    main()
