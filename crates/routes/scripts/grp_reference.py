#!/usr/bin/env python3
"""Development oracle for the Rust route planner.

Plans Bench2Drive routes on CARLA's own map code (PyPI `carla` wheel, offline `carla.Map`) with an
independent re-statement of the GlobalRoutePlanner / interpolate_trajectory behaviour, and prints
the dense length next to the `meta.route_length` CARLA recorded. Written for this project; it needs
no networkx (the A* below follows networkx's queue order: (f, insertion counter)).

usage: grp_reference.py ROUTES.xml RESULTS_DIR MAPS_DIR [--dump OUT_DIR]
"""
import glob
import heapq
import json
import math
import os
import sys
import time
import xml.etree.ElementTree as ET

import carla

RES = 1.0
LANEFOLLOW, LEFT, RIGHT, STRAIGHT, CHANGELEFT, CHANGERIGHT, VOID = (
    "LANEFOLLOW", "LEFT", "RIGHT", "STRAIGHT", "CHANGELANELEFT", "CHANGELANERIGHT", "VOID")


def loc_tuple(wp):
    l = wp.transform.location
    return (l.x, l.y, l.z)


def fwd(wp):
    v = wp.transform.rotation.get_forward_vector()
    return (v.x, v.y, v.z)


def unit(a, b):
    d = (b[0] - a[0], b[1] - a[1], b[2] - a[2])
    n = math.sqrt(d[0] ** 2 + d[1] ** 2 + d[2] ** 2) + 2.220446049250313e-16
    return (d[0] / n, d[1] / n, d[2] / n)


def cross_z(a, b):
    return a[0] * b[1] - a[1] * b[0]


class Planner:
    def __init__(self, cmap):
        self.map = cmap
        self.segments = []
        for wp1, wp2 in cmap.get_topology():
            end = wp2.transform.location
            path = []
            if wp1.transform.location.distance(end) > RES:
                w = wp1.next(RES)[0]
                while w.transform.location.distance(end) > RES:
                    path.append(w)
                    w = w.next(RES)[0]
            else:
                path.append(wp1.next(RES)[0])
            key1 = tuple(float(round(c)) for c in loc_tuple(wp1))  # round() is half-to-even like numpy
            key2 = tuple(float(round(c)) for c in loc_tuple(wp2))
            self.segments.append(dict(entry=wp1, exit=wp2, k1=key1, k2=key2, path=path))
        self.node_of = {}
        self.vertex = {}
        self.adj = {}  # node -> dict(succ -> edge), insertion ordered
        self.lane_edge = {}
        for seg in self.segments:
            for k in (seg["k1"], seg["k2"]):
                if k not in self.node_of:
                    nid = len(self.node_of)
                    self.node_of[k] = nid
                    self.vertex[nid] = k
                    self.adj[nid] = {}
            n1, n2 = self.node_of[seg["k1"]], self.node_of[seg["k2"]]
            e = seg["entry"]
            self.lane_edge[(e.road_id, e.section_id, e.lane_id)] = (n1, n2)
            self.adj[n1][n2] = dict(length=len(seg["path"]) + 1, path=seg["path"], entry=seg["entry"],
                                    exit=seg["exit"], exit_vec=fwd(seg["exit"]),
                                    net_vec=unit(loc_tuple(seg["entry"]), loc_tuple(seg["exit"])),
                                    junction=seg["entry"].is_junction, kind=LANEFOLLOW)
        loose = 0
        for seg in self.segments:
            x = seg["exit"]
            key = (x.road_id, x.section_id, x.lane_id)
            if key in self.lane_edge:
                continue
            loose += 1
            n1, n2 = self.node_of[seg["k2"]], -loose
            self.lane_edge[key] = (n1, n2)
            path = []
            nxt = x.next(RES)
            while nxt and (nxt[0].road_id, nxt[0].section_id, nxt[0].lane_id) == key:
                path.append(nxt[0])
                nxt = nxt[0].next(RES)
            if path:
                self.vertex[n2] = loc_tuple(path[-1])
                self.adj.setdefault(n2, {})
                self.adj[n1][n2] = dict(length=len(path) + 1, path=path, entry=x, exit=path[-1],
                                        exit_vec=None, net_vec=None, junction=x.is_junction, kind=LANEFOLLOW)
        for seg in self.segments:
            if seg["entry"].is_junction:
                continue
            found = {CHANGELEFT: False, CHANGERIGHT: False}
            for w in seg["path"]:
                for kind, mark, flag, side in ((CHANGERIGHT, w.right_lane_marking, carla.LaneChange.Right, w.get_right_lane),
                                               (CHANGELEFT, w.left_lane_marking, carla.LaneChange.Left, w.get_left_lane)):
                    if found[kind] or not mark or not (mark.lane_change & flag):
                        continue
                    o = side()
                    if o is None or o.lane_type != carla.LaneType.Driving or o.road_id != w.road_id:
                        continue
                    tgt = self.localize(o.transform.location)
                    if tgt is None:
                        continue
                    self.adj[self.node_of[seg["k1"]]][tgt[0]] = dict(length=0, path=[], entry=w, exit=o, exit_vec=None,
                                                                      net_vec=None, junction=False, kind=kind)
                    found[kind] = True
                if found[CHANGELEFT] and found[CHANGERIGHT]:
                    break
        self.prev_decision = VOID
        self.junction_end = -1

    def localize(self, loc):
        w = self.map.get_waypoint(loc)
        return self.lane_edge.get((w.road_id, w.section_id, w.lane_id))

    def h(self, a, b):
        va, vb = self.vertex[a], self.vertex[b]
        return math.sqrt(sum((p - q) ** 2 for p, q in zip(va, vb)))

    def astar(self, src, dst):
        counter = 0
        queue = [(0.0, counter, src, 0, None)]
        enq, explored = {}, {}
        while queue:
            _, _, cur, dist, parent = heapq.heappop(queue)
            if cur == dst:
                out = [cur]
                p = parent
                while p is not None:
                    out.append(p)
                    p = explored[p]
                return out[::-1]
            if cur in explored:
                if explored[cur] is None:
                    continue
                if enq[cur][0] < dist:
                    continue
            explored[cur] = parent
            for nb, e in self.adj[cur].items():
                nc = dist + e["length"]
                if nb in enq:
                    if enq[nb][0] <= nc:
                        continue
                    hh = enq[nb][1]
                else:
                    hh = self.h(nb, dst)
                enq[nb] = (nc, hh)
                counter += 1
                heapq.heappush(queue, (nc + hh, counter, nb, nc, cur))
        raise RuntimeError("no path")

    def last_junction_edge(self, i, route):
        last_e, last_n = None, None
        for k in range(i, len(route) - 1):
            e = self.adj[route[k]][route[k + 1]]
            if route[k] == route[i]:
                last_e = e
            if e["kind"] == LANEFOLLOW and e["junction"]:
                last_e, last_n = e, route[k + 1]
            else:
                break
        return last_n, last_e

    def decide(self, i, route):
        prev, cur, nxt = route[i - 1], route[i], route[i + 1]
        ne = self.adj[cur][nxt]
        if i == 0:
            d = ne["kind"]
        elif (self.prev_decision != VOID and self.junction_end > 0 and self.junction_end != prev
              and ne["kind"] == LANEFOLLOW and ne["junction"]):
            d = self.prev_decision
        else:
            self.junction_end = -1
            ce = self.adj[prev][cur]
            if ce["kind"] == LANEFOLLOW and not ce["junction"] and ne["kind"] == LANEFOLLOW and ne["junction"]:
                last_n, tail = self.last_junction_edge(i, route)
                self.junction_end = last_n if last_n is not None else -1
                if tail is not None:
                    ne = tail
                cv, nv = ce["exit_vec"], ne["exit_vec"]
                if cv is None or nv is None:
                    return ne["kind"]  # note: previous decision deliberately not updated here
                crosses = [cross_z(cv, e["net_vec"]) for n, e in self.adj[cur].items()
                           if e["kind"] == LANEFOLLOW and n != route[i + 1]]
                nc = cross_z(cv, nv)
                dot = sum(a * b for a, b in zip(cv, nv))
                norm = math.sqrt(sum(a * a for a in cv)) * math.sqrt(sum(a * a for a in nv))
                dev = math.acos(max(-1.0, min(1.0, dot / norm)))
                if not crosses:
                    crosses = [0.0]
                if dev < math.radians(35):
                    d = STRAIGHT
                elif nc < min(crosses):
                    d = LEFT
                elif nc > max(crosses):
                    d = RIGHT
                elif nc < 0:
                    d = LEFT
                elif nc > 0:
                    d = RIGHT
                else:
                    d = None
            else:
                d = ne["kind"]
        self.prev_decision = d
        return d

    def trace(self, origin, dest):
        src, dst = self.localize(origin), self.localize(dest)
        route = self.astar(src[0], dst[0]) + [dst[1]]
        cur = self.map.get_waypoint(origin)
        dwp = self.map.get_waypoint(dest)
        out = []
        for i in range(len(route) - 1):
            opt = self.decide(i, route)
            e = self.adj[route[i]][route[i + 1]]
            if e["kind"] not in (LANEFOLLOW, VOID):
                out.append((cur, opt))
                x = e["exit"]
                ne = self.adj[self.lane_edge[(x.road_id, x.section_id, x.lane_id)][0]][
                    self.lane_edge[(x.road_id, x.section_id, x.lane_id)][1]]
                if ne["path"]:
                    k = min(len(ne["path"]) - 1, closest(cur, ne["path"]) + 5)
                    cur = ne["path"][k]
                else:
                    cur = ne["exit"]
                out.append((cur, opt))
                continue
            path = [e["entry"]] + e["path"] + [e["exit"]]
            start = closest(cur, path)
            last = len(route) - i <= 2
            for w in path[start:]:
                cur = w
                out.append((w, opt))
                if last and w.transform.location.distance(dest) < 2 * RES:
                    break
                if last and (w.road_id, w.section_id, w.lane_id) == (dwp.road_id, dwp.section_id, dwp.lane_id):
                    if start > closest(dwp, path):
                        break
        return out


def closest(wp, lst):
    best, bi = float("inf"), -1
    l0 = wp.transform.location
    for i, w in enumerate(lst):
        d = w.transform.location.distance(l0)
        if d < best:
            best, bi = d, i
    return bi


def main():
    routes_xml, results_dir, maps_dir = sys.argv[1:4]
    dump = sys.argv[5] if len(sys.argv) > 5 and sys.argv[4] == "--dump" else None
    want = {}
    for f in glob.glob(os.path.join(results_dir, "*.json")):
        for rec in json.load(open(f))["_checkpoint"]["records"]:
            want[rec["route_id"].split("_")[1]] = rec["meta"]["route_length"]
    planners = {}
    errs = []
    timing = {}  # town -> [map_s, graph_s, trace_s, routes]
    for route in ET.parse(routes_xml).getroot():
        town = route.get("town")
        xodr = os.path.join(maps_dir, town + ".xodr")
        if route.get("id") not in want or not os.path.exists(xodr):
            continue
        tm = timing.setdefault(town, [0.0, 0.0, 0.0, 0])
        if town not in planners:
            t0 = time.perf_counter()
            planners[town] = carla.Map(town, open(xodr).read())
            tm[0] += time.perf_counter() - t0
        t0 = time.perf_counter()
        p = Planner(planners[town])  # fresh planner per route, like interpolate_trajectory
        t1 = time.perf_counter()
        kps = [carla.Location(float(q.get("x")), float(q.get("y")), float(q.get("z"))) for q in route.find("waypoints")]
        dense = []
        for a, b in zip(kps, kps[1:]):
            dense += p.trace(a, b)
        t2 = time.perf_counter()
        tm[1] += t1 - t0
        tm[2] += t2 - t1
        tm[3] += 1
        # The Leaderboard spawns the ego at route[0] raised by 0.5 m and that edit reaches the route
        # itself (shared Transform) before the length is taken: the first gap is measured from z+0.5.
        pts = [loc_tuple(w) for w, _ in dense]
        pts[0] = (pts[0][0], pts[0][1], pts[0][2] + 0.5)
        length = 0.0
        for a, b in zip(pts, pts[1:]):
            length += math.sqrt((b[0] - a[0]) ** 2 + (b[1] - a[1]) ** 2 + (b[2] - a[2]) ** 2)
        length = round(length, 3)
        err = length - want[route.get("id")]
        errs.append(err)
        print(f"{route.get('id'):>6} {town:9} n={len(dense):4} len={length:9.3f} carla={want[route.get('id')]:9.3f} err={err:+.3f}")
        if dump:
            os.makedirs(dump, exist_ok=True)
            with open(os.path.join(dump, f"route_{route.get('id')}.csv"), "w") as fh:
                fh.write("x,y,z,yaw,road_id,section_id,lane_id,s,option\n")
                for w, o in dense:
                    t = w.transform
                    fh.write(f"{t.location.x:.6f},{t.location.y:.6f},{t.location.z:.6f},{t.rotation.yaw:.6f},"
                             f"{w.road_id},{w.section_id},{w.lane_id},{w.s:.6f},{o}\n")
    print(f"routes={len(errs)} max|err|={max(abs(e) for e in errs):.3f} mean={sum(errs)/len(errs):+.3f}")
    print(f"{'town':<9} {'map_ms':>8} {'graph_ms/route':>15} {'trace_ms':>9} {'routes':>7}")
    tot = [0.0, 0.0, 0.0, 0]
    for town, (m, g, t, n) in timing.items():
        print(f"{town:<9} {m*1e3:8.1f} {g*1e3/n:15.1f} {t*1e3:9.1f} {n:7d}")
        tot = [tot[0] + m, tot[1] + g, tot[2] + t, tot[3] + n]
    print(f"{'total':<9} {tot[0]*1e3:8.1f} {'':>15} {tot[2]*1e3:9.1f} {tot[3]:7d}   graph builds {tot[1]*1e3:.1f} ms in all")


if __name__ == "__main__":
    main()
