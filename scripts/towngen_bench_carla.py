#!/usr/bin/env python3
"""Reference for the town benchmark: how long libcarla (PyPI `carla` wheel, offline) takes to
build `carla.Map` from the same generated file, with CPU time and peak RSS.

Usage: towngen_bench_carla.py TOWN.xodr
"""
import resource
import sys
import time

import carla

path = sys.argv[1]
t0, c0 = time.perf_counter(), time.process_time()
text = open(path).read()
m = carla.Map("towngen", text)
wall, cpu = time.perf_counter() - t0, time.process_time() - c0
peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(f"libcarla carla.Map(name, text) on {path} ({len(text) / 1e6:.1f} MB): "
      f"{wall:.3f} s wall, {cpu:.2f} s CPU, peak RSS {peak_mb:.0f} MB, "
      f"{len(m.get_topology())} topology pairs")
