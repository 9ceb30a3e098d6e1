#!/usr/bin/env python3
"""CARLA's answers for waypoint.previous(2.0), from libcarla itself (PyPI `carla` wheel,
offline: carla.Map(name, xodr_text) needs no server).

For every waypoint of carla.Map.generate_waypoints(2.0), in CARLA's order, one row per
waypoint that previous(2.0) returns: src_idx, k, road_id, lane_id, s.

usage: carla_previous.py TOWN.xodr OUT.csv
"""
import csv
import os
import sys

import carla


def main():
    xodr, out = sys.argv[1], sys.argv[2]
    with open(xodr, encoding="utf-8") as f:
        text = f.read()
    town = carla.Map(os.path.splitext(os.path.basename(xodr))[0], text)
    with open(out, "w", newline="", encoding="utf-8") as fd:
        w = csv.writer(fd)
        w.writerow(["src_idx", "k", "road_id", "lane_id", "s"])
        for i, wp in enumerate(town.generate_waypoints(2.0)):
            for k, p in enumerate(wp.previous(2.0)):
                w.writerow([i, k, p.road_id, p.lane_id, f"{p.s:.4f}"])


if __name__ == "__main__":
    main()
