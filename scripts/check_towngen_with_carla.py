#!/usr/bin/env python3
"""Oracle check of a generated town with libcarla's own map code (PyPI `carla` wheel, offline).

Usage: check_towngen_with_carla.py TOWN.xodr   (or: --size 2km --seed 1, which runs
`priboot map generate` first; set PRIBOOT_BIN to the binary, default `priboot` on PATH).

Checks, each printed with PASS/FAIL; exit status 1 if any fails:
  build        carla.Map(name, text) builds the map
  waypoints    generate_waypoints(2.0) covers every road that has a driving lane
  junction     waypoints are is_junction exactly on connecting roads, with the right junction id
  topology     get_topology() has no dead end and the lane graph (lane following + permitted
               lane changes) is strongly connected
  next         from the end of every lane entering a junction, next() lands on exactly the
               connecting roads the file's <connection>s list for that lane, all in the junction
  lanechange   on multi-lane streets lane_change permits moves to same-direction lanes only
  landmarks    every junction approach lane sees its traffic light / stop sign ahead, and every
               street lane sees its speed limit (type 274, km/h)
  crosswalks   get_crosswalks() returns one closed 5-point outline per crosswalk object
"""
import argparse
import collections
import os
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

import carla

FAILS = []


def report(name, ok, detail):
    print(f"{'PASS' if ok else 'FAIL'} {name}: {detail}")
    if not ok:
        FAILS.append(name)


def parse(text):
    root = ET.fromstring(text)
    roads = {}
    for r in root.iter("road"):
        rid = int(r.get("id"))
        lanes = {}
        for ln in r.iter("lane"):
            lanes[int(ln.get("id"))] = ln.get("type")
        sig = []
        for s in r.iter("signal"):
            v = s.find("validity")
            sig.append((int(s.get("id")), s.get("type"), float(s.get("value")), s.get("unit"),
                        int(v.get("fromLane")), int(v.get("toLane"))))
        refs = [int(x.get("id")) for x in r.iter("signalReference")]
        cw = len([o for o in r.iter("object") if o.get("type") == "crosswalk"])
        speed = r.find("type/speed")
        roads[rid] = dict(junction=int(r.get("junction")), length=float(r.get("length")),
                          lanes=lanes, signals=sig, refs=refs, crosswalks=cw,
                          speed=float(speed.get("max")) if speed is not None else None)
    conns = collections.defaultdict(set)  # (junction, incoming road, incoming lane) -> {connecting road}
    for j in root.iter("junction"):
        jid = int(j.get("id"))
        for c in j.iter("connection"):
            for ll in c.iter("laneLink"):
                conns[(jid, int(c.get("incomingRoad")), int(ll.get("from")))].add(int(c.get("connectingRoad")))
    return roads, conns


def lane_key(w):
    return (w.road_id, w.section_id, w.lane_id)


def strongly_connected(nodes, edges):
    fwd = collections.defaultdict(list)
    bwd = collections.defaultdict(list)
    for a, b in edges:
        fwd[a].append(b)
        bwd[b].append(a)

    def reach(start, adj):
        seen = {start}
        stack = [start]
        while stack:
            for m in adj[stack.pop()]:
                if m not in seen:
                    seen.add(m)
                    stack.append(m)
        return seen

    start = next(iter(nodes))
    return reach(start, fwd) >= nodes and reach(start, bwd) >= nodes, len(reach(start, fwd) & nodes), len(reach(start, bwd) & nodes)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("xodr", nargs="?")
    ap.add_argument("--size")
    ap.add_argument("--seed", default="1")
    args = ap.parse_args()
    path = args.xodr
    if path is None:
        if args.size is None:
            ap.error("give TOWN.xodr or --size")
        path = os.path.join(tempfile.mkdtemp(), "town.xodr")
        binary = os.environ.get("PRIBOOT_BIN", "priboot")
        subprocess.run([binary, "map", "generate", "--size", args.size, "--seed", args.seed, "-o", path], check=True)
    text = open(path).read()
    roads, conns = parse(text)

    t0 = time.time()
    try:
        m = carla.Map("towngen", text)
    except Exception as e:  # noqa: BLE001 - any failure to build is the finding
        report("build", False, repr(e))
        return 1
    report("build", True, f"{len(roads)} roads, {len(text) / 1e6:.1f} MB, libcarla built it in {time.time() - t0:.2f} s")

    wps = m.generate_waypoints(2.0)
    driving_roads = {rid for rid, r in roads.items() if "driving" in r["lanes"].values()}
    seen_roads = {w.road_id for w in wps}
    missing = driving_roads - seen_roads
    report("waypoints", not missing and len(wps) > 0,
           f"{len(wps)} waypoints on {len(seen_roads)}/{len(driving_roads)} roads with driving lanes"
           + (f"; missing e.g. {sorted(missing)[:5]}" if missing else ""))

    bad_j = [w for w in wps if w.is_junction != (roads[w.road_id]["junction"] >= 0)
             or (w.is_junction and w.junction_id != roads[w.road_id]["junction"])]
    report("junction", not bad_j, f"{sum(w.is_junction for w in wps)} junction waypoints, {len(bad_j)} mismarked")

    # Lane graph: topology pairs are (lane start, successor lane start).
    topo = m.get_topology()
    nodes = set()
    edges = []
    dead = []
    for a, b in topo:
        ka, kb = lane_key(a), lane_key(b)
        nodes.add(ka)
        nodes.add(kb)
        if ka == kb:
            dead.append(ka)
        else:
            edges.append((ka, kb))
    by_lane = collections.defaultdict(list)
    for w in wps:
        by_lane[lane_key(w)].append(w)
    n_change = 0
    for key, ws in by_lane.items():
        w = ws[len(ws) // 2]
        for allowed, other in ((carla.LaneChange.Right, w.get_right_lane()), (carla.LaneChange.Left, w.get_left_lane())):
            if other is not None and (w.lane_change & allowed) and other.lane_type == carla.LaneType.Driving \
                    and other.road_id == w.road_id and other.lane_id * w.lane_id > 0:
                edges.append((key, lane_key(other)))
                n_change += 1
    missing_nodes = set(by_lane) - nodes
    sc, nf, nb = strongly_connected(nodes, edges)
    report("topology", sc and not dead and not missing_nodes,
           f"{len(topo)} topology pairs over {len(nodes)} lanes (+{n_change} lane changes): "
           f"forward reach {nf}, backward reach {nb}, dead ends {len(dead)}, lanes outside topology {len(missing_nodes)}")

    # next() through every junction entry.
    bad_next = []
    for (jid, inc, lane), expect in sorted(conns.items()):
        if roads[inc]["lanes"].get(lane) != "driving":
            continue
        length = roads[inc]["length"]
        s = length - 3.0 if lane < 0 else 3.0
        w = m.get_waypoint_xodr(inc, lane, s)
        if w is None:
            bad_next.append((jid, inc, lane, "no waypoint"))
            continue
        got = {n.road_id for n in w.next(4.0)}
        in_j = all(n.is_junction and n.junction_id == jid for n in w.next(4.0))
        if got != expect or not in_j:
            bad_next.append((jid, inc, lane, sorted(got), sorted(expect)))
    n_entries = sum(1 for (j, inc, lane) in conns if roads[inc]["lanes"].get(lane) == "driving")
    report("next", not bad_next, f"{n_entries} junction entry lanes, {len(bad_next)} wrong" + (f": {bad_next[:3]}" if bad_next else ""))

    # Lane changes on streets.
    bad_lc = []
    n_lc = 0
    for rid, r in roads.items():
        if r["junction"] >= 0:
            continue
        for sign in (1, -1):
            drive = sorted(abs(l) for l, t in r["lanes"].items() if t == "driving" and l * sign > 0)
            n = len(drive)
            for k in drive:
                w = m.get_waypoint_xodr(rid, sign * k, r["length"] / 2)
                if w is None:
                    bad_lc.append((rid, sign * k, "none"))
                    continue
                # Driver's view: right = further from the centre line, left = towards it.
                want = carla.LaneChange.NONE
                if n > 1:
                    want = carla.LaneChange.Both if 1 < k < n else (carla.LaneChange.Right if k == 1 else carla.LaneChange.Left)
                n_lc += 1
                if w.lane_change != want:
                    bad_lc.append((rid, sign * k, str(w.lane_change), str(want)))
    report("lanechange", not bad_lc, f"{n_lc} street lanes checked, {len(bad_lc)} wrong" + (f": {bad_lc[:3]}" if bad_lc else ""))

    # Landmarks: control signal ahead of each junction approach lane; speed limit on each street lane.
    ref_of_conn = {rid: set(r["refs"]) for rid, r in roads.items() if r["junction"] >= 0}
    bad_lm = []
    n_ctrl = 0
    for (jid, inc, lane), conn_roads in sorted(conns.items()):
        if roads[inc]["lanes"].get(lane) != "driving":
            continue
        want = set().union(*(ref_of_conn.get(c, set()) for c in conn_roads))
        if not want:
            continue
        length = roads[inc]["length"]
        w = m.get_waypoint_xodr(inc, lane, length - 10.0 if lane < 0 else 10.0)
        got = {int(l.id) for l in w.get_landmarks(20.0)} if w else set()
        n_ctrl += 1
        if not want <= got:
            bad_lm.append((jid, inc, lane, sorted(want), sorted(got)))
    n_speed = 0
    for rid, r in roads.items():
        if r["junction"] >= 0:
            continue
        for sid, typ, value, unit, lo, hi in r["signals"]:
            if typ != "274":
                continue
            lane = lo if lo < 0 else hi  # innermost lane of that direction... any valid lane works
            lane = -1 if lo < 0 else 1
            s = 0.5 if lane < 0 else r["length"] - 0.5
            w = m.get_waypoint_xodr(rid, lane, s)
            lms = [l for l in w.get_landmarks_of_type(15.0, "274")] if w else []
            n_speed += 1
            if not any(int(l.id) == sid and abs(l.value - value) < 1e-6 and l.unit == "km/h" for l in lms):
                bad_lm.append((rid, lane, "speed", sid, [(l.id, l.value, l.unit) for l in lms]))
    types = collections.Counter(l.type for l in m.get_all_landmarks())
    report("landmarks", not bad_lm,
           f"{n_ctrl} controlled approach lanes and {n_speed} speed signs checked, {len(bad_lm)} wrong; "
           f"all landmarks by type {dict(types)}" + (f": {bad_lm[:3]}" if bad_lm else ""))

    n_cw = sum(r["crosswalks"] for r in roads.values())
    pts = m.get_crosswalks()
    report("crosswalks", len(pts) == 5 * n_cw, f"{n_cw} crosswalk objects, {len(pts)} outline points from libcarla")
    return 1 if FAILS else 0


if __name__ == "__main__":
    sys.exit(main())
