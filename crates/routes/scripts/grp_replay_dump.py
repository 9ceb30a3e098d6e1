#!/usr/bin/env python3
"""Record every map answer the planner of grp_reference.py uses, for a replay test of the Rust
planner that is independent of the map engine's accuracy.

Plans the same seeded random routes as grp_random_routes.py on CARLA's map and writes
<out>/<Town>_grp_replay.json: the topology in CARLA's order, every next(1.0) /
get_left_lane / get_right_lane / get_waypoint answer the planner asked for, as [query, answer]
pairs, and per route the exact keypoints and the dense route.
A Rust RoadNetwork that answers from this file must make the Rust planner produce the same
dense routes, point for point.

usage: grp_replay_dump.py <Town.xodr> <out_dir> [n_routes=20] [seed=7]
"""
import json
import os
import random
import struct
import sys

import carla

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import grp_reference  # noqa: E402


def bits(x):
    return struct.unpack("<Q", struct.pack("<d", float(x)))[0]


def lane_change_bits(w):
    # The planner looks at the markings: right marking's Right bit, left marking's Left bit.
    r = 1 if (w.right_lane_marking and (w.right_lane_marking.lane_change & carla.LaneChange.Right)) else 0
    l = 2 if (w.left_lane_marking and (w.left_lane_marking.lane_change & carla.LaneChange.Left)) else 0
    return r | l


def ser(w):
    if w is None:
        return None
    t = w.transform
    return [w.road_id, w.section_id, w.lane_id, w.s, t.location.x, t.location.y, t.location.z,
            t.rotation.pitch, t.rotation.yaw, t.rotation.roll, bool(w.is_junction),
            w.lane_type == carla.LaneType.Driving, lane_change_bits(w)]


def wkey(w):
    return f"{w.road_id}:{w.section_id}:{w.lane_id}:{bits(w.s)}"


def lkey(l):
    return f"{bits(l.x)}:{bits(l.y)}:{bits(l.z)}"


class Recorder:
    def __init__(self):
        self.next, self.left, self.right, self.get = {}, {}, {}, {}


class WP:
    """carla.Waypoint proxy that records the queries the planner makes."""

    def __init__(self, w, rec):
        self._w, self._rec = w, rec

    def __getattr__(self, name):
        return getattr(self._w, name)

    def next(self, d):
        assert d == 1.0
        out = self._w.next(d)
        self._rec.next[wkey(self._w)] = [ser(self._w), [ser(x) for x in out]]
        return [WP(x, self._rec) for x in out]

    def get_left_lane(self):
        o = self._w.get_left_lane()
        self._rec.left[wkey(self._w)] = [ser(self._w), ser(o)]
        return None if o is None else WP(o, self._rec)

    def get_right_lane(self):
        o = self._w.get_right_lane()
        self._rec.right[wkey(self._w)] = [ser(self._w), ser(o)]
        return None if o is None else WP(o, self._rec)


class RecMap:
    def __init__(self, cmap, rec):
        self._m, self._rec = cmap, rec

    def get_topology(self):
        return [(WP(a, self._rec), WP(b, self._rec)) for a, b in self._m.get_topology()]

    def get_waypoint(self, loc):
        w = self._m.get_waypoint(loc)
        self._rec.get[lkey(loc)] = [[loc.x, loc.y, loc.z], ser(w)]
        return None if w is None else WP(w, self._rec)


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
    rec = Recorder()
    rmap = RecMap(cmap, rec)
    pool = [w.transform.location for w in cmap.generate_waypoints(2.0) if interior(w)]
    planner = grp_reference.Planner(rmap)  # graph built once; routes reset the turn state
    routes = []
    tries = 0
    while len(routes) < n and tries < 50 * n:
        tries += 1
        k = rng.randint(3, 5)
        kps = [rng.choice(pool)]
        while len(kps) < k:
            c = rng.choice(pool)
            if 60.0 <= c.distance(kps[-1]) <= 400.0:
                kps.append(c)
        planner.prev_decision, planner.junction_end = grp_reference.VOID, -1
        try:
            dense = []
            for a, b in zip(kps, kps[1:]):
                dense += planner.trace(a, b)
        except Exception:
            continue
        routes.append({
            "keypoints": [[p.x, p.y, p.z] for p in kps],
            "dense": [ser(w)[:7] + [o] for w, o in dense],
        })
    topo = [[ser(a), ser(b)] for a, b in cmap.get_topology()]
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, f"{town}_grp_replay.json"), "w") as fh:
        # Lists of [query, answer]: the reader keys them by the values it parses, so the keys
        # agree with the waypoints and locations it builds from the same text.
        json.dump({"topology": topo, "next": list(rec.next.values()), "left": list(rec.left.values()),
                   "right": list(rec.right.values()), "get_waypoint": list(rec.get.values()),
                   "routes": routes}, fh)
    print(f"{town}: {len(routes)} routes, {len(rec.next)} next answers")


if __name__ == "__main__":
    main()
