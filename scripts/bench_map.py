#!/usr/bin/env python3
"""Side-by-side map timings: libcarla (PyPI `carla` wheel, offline carla.Map) vs priboot-map.

Usage (from the repo root):
    /root/.cache/carla-venv/bin/python scripts/bench_map.py [--towns Town04 Town01] [--runs 5]

For each town, alternately in one run (same machine load for both):
  libcarla: carla.Map(name, text) build, generate_waypoints(2.0), get_waypoint per call
            (from Python, so that one includes the binding's overhead), best of --runs;
  priboot:  `cargo bench -p priboot-map --bench map -- <xodr>` (release, best of 7/5).
Both wall time and this thread's CPU time are reported (the machine is shared).
Prints a table with the ratio ours / libcarla. The map files are read from
../shared/data/maps (or --maps DIR).
"""
import argparse
import os
import re
import subprocess
import sys
import time


def timed(f):
    """(wall s, this thread's CPU s, result): CPU time leaves out waiting for a core."""
    c0, t0 = time.thread_time(), time.perf_counter()
    r = f()
    return time.perf_counter() - t0, time.thread_time() - c0, r


def bench_carla(path, runs):
    import carla
    text = open(path).read()
    name = os.path.splitext(os.path.basename(path))[0]
    build = gen = build_cpu = gen_cpu = float("inf")
    cmap = wps = None
    cpu_total = 0.0
    for _ in range(runs):
        w, c, cmap = timed(lambda: carla.Map(name, text))
        build, cpu_total = min(build, w), cpu_total + c
    build_cpu = cpu_total / runs
    # CPU clocks tick coarsely: CPU time is the mean over the runs, wall time the best.
    cpu_total = 0.0
    for _ in range(runs * 10):
        w, c, wps = timed(lambda: cmap.generate_waypoints(2.0))
        gen, cpu_total = min(gen, w), cpu_total + c
    gen_cpu = cpu_total / (runs * 10)
    locs = [w.transform.location for w in wps[:2000]]
    w, c, _ = timed(lambda: [cmap.get_waypoint(loc) for loc in locs])
    return {"build_ms": build * 1e3, "build_cpu_ms": build_cpu * 1e3,
            "generate_waypoints_2_ms": gen * 1e3, "generate_waypoints_2_cpu_ms": gen_cpu * 1e3,
            "waypoints": len(wps), "get_waypoint_ns": w / len(locs) * 1e9,
            "get_waypoint_cpu_ns": c / len(locs) * 1e9}


def bench_ours(path):
    cmd = ["cargo", "bench", "-q", "-p", "priboot-map", "--bench", "map", "--", path]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    line = [l for l in out.splitlines() if l.startswith("map=")][-1]
    vals = dict(kv.split("=", 1) for kv in line.split())
    return {k: float(v) for k, v in vals.items() if re.fullmatch(r"[0-9.]+", v)}


def main():
    ap = argparse.ArgumentParser()
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--maps", default=os.path.join(here, "..", "..", "shared", "data", "maps"))
    ap.add_argument("--towns", nargs="*", default=["Town04", "Town01", "Town10HD"])
    ap.add_argument("--runs", type=int, default=5)
    args = ap.parse_args()
    # Build the bench binary first so compile time is not measured.
    subprocess.run(["cargo", "bench", "-q", "-p", "priboot-map", "--bench", "map", "--no-run"], check=True)
    rows = []
    for town in args.towns:
        path = os.path.abspath(os.path.join(args.maps, town + ".xodr"))
        c = bench_carla(path, args.runs)
        o = bench_ours(path)
        rows.append((town, c, o))
    print("%-9s %-34s %12s %12s %8s" % ("town", "measure", "libcarla", "priboot", "ratio"))
    for town, c, o in rows:
        for key, label in [("build_ms", "build (ms)"),
                           ("build_cpu_ms", "build, CPU time (ms)"),
                           ("generate_waypoints_2_ms", "generate_waypoints(2) (ms)"),
                           ("generate_waypoints_2_cpu_ms", "generate_waypoints(2), CPU (ms)"),
                           ("get_waypoint_ns", "get_waypoint (ns/query)"),
                           ("get_waypoint_cpu_ns", "get_waypoint, CPU (ns/query)")]:
            print("%-9s %-34s %12.3f %12.3f %8.3f" % (town, label, c[key], o[key], o[key] / c[key]))
        print("%-9s %-34s %12s %12.3f" % (town, "get_waypoint near lanes, CPU (ns)", "",
                                          o["get_waypoint_near_cpu_ns"]))
        print("%-9s %-34s %12d %12d" % (town, "waypoints", c["waypoints"], o["waypoints"]))
    print("(libcarla's get_waypoint is timed from Python on its generated waypoints and includes"
          " the binding's overhead; priboot's is native, 20k seeded queries, half near lanes."
          " CPU = this thread's time on a core, which leaves out waiting on a loaded machine.)")


if __name__ == "__main__":
    sys.exit(main())
