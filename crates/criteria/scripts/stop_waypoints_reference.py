"""Replays scenario_runner's RunningRedLightTest stop-waypoint construction on CARLA's own
map (PyPI `carla`, offline `carla.Map`) for the light actors priboot-criteria derives, and
compares with the stop waypoints priboot computes on its own map engine.

usage: cargo run -q -p priboot-criteria --example dump_signals -- MAP.xodr > signals.jsonl
       /root/.cache/carla-venv/bin/python crates/criteria/scripts/stop_waypoints_reference.py MAP.xodr signals.jsonl
"""
import json
import math
import sys

import carla


def rotate(x, y, yaw_deg):
    c, s = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
    return c * x - s * y, s * x + c * y


def world_point(loc, yaw_deg, local):
    # The actors priboot derives have pitch = roll = 0: a yaw rotation is the full transform.
    dx, dy = rotate(local[0], local[1], yaw_deg)
    return carla.Location(x=loc[0] + dx, y=loc[1] + dy, z=loc[2] + local[2])


def stop_waypoints(cmap, actor):
    centre = world_point(actor["loc"], actor["yaw"], actor["trigger"])
    ext_x = actor["extent"][0]
    # numpy.arange(-0.9 * ext_x, 0.9 * ext_x, 1.0), written out.
    start, stop = -0.9 * ext_x, 0.9 * ext_x
    n = max(0, math.ceil(stop - start))
    initial = []
    for k in range(n):
        dx, dy = rotate(start + k, 0.0, actor["yaw"])
        wp = cmap.get_waypoint(carla.Location(x=centre.x + dx, y=centre.y + dy, z=centre.z))
        if not initial or initial[-1].road_id != wp.road_id or initial[-1].lane_id != wp.lane_id:
            initial.append(wp)
    out = []
    for wp in initial:
        while not wp.is_intersection:
            nxt = wp.next(0.5)
            if nxt and not nxt[0].is_intersection:
                wp = nxt[0]
            else:
                break
        out.append((wp.road_id, wp.lane_id, wp.s))
    return out


def main():
    xodr, jsonl = sys.argv[1], sys.argv[2]
    with open(xodr) as f:
        cmap = carla.Map("town", f.read())
    n = same = 0
    worst = 0.0
    diffs = []
    for line in open(jsonl):
        actor = json.loads(line)
        if actor["kind"] != "light":
            continue
        ref = stop_waypoints(cmap, actor)
        ours = [tuple(w) for w in actor["stop_waypoints"]]
        n += 1
        ok = len(ref) == len(ours) and all(r[:2] == (o[0], o[1]) for r, o in zip(ref, ours))
        if ok:
            same += 1
            diffs += [abs(r[2] - o[2]) for r, o in zip(ref, ours)]
            worst = max([worst] + diffs)
        else:
            print(f"light {actor['id']}: carla {ref} priboot {ours}")
    close = sum(d < 0.01 for d in diffs)
    print(f"{same} of {n} lights: same stop lanes; {close} of {len(diffs)} stop waypoints within"
          f" 1 cm of CARLA's, worst s difference {worst:.3f} m")


if __name__ == "__main__":
    main()
