#!/usr/bin/env python3
"""Checks priboot-bev's INTER_AREA resize against OpenCV's on real BEV frames.

Usage: bev_resize_check.py DIR [DIR ...]
Each DIR holds full.png (a 1000x800 BEV) and resize256.png (priboot's area resize of it),
as written by `cargo run --release -p priboot-bev --example bev_demo -- MAP DIR`.
Needs opencv-python-headless and numpy. Prints, per DIR, the share of equal bytes and the
largest difference; exits 1 if any byte differs by more than 1 (rounding of f32 sums).
"""
import sys

import cv2
import numpy as np


def main(dirs):
    worst = 0
    for d in dirs:
        full = cv2.imread(f"{d}/full.png", cv2.IMREAD_COLOR)
        ours = cv2.imread(f"{d}/resize256.png", cv2.IMREAD_COLOR)
        ref = cv2.resize(full, (256, 256), interpolation=cv2.INTER_AREA)
        diff = np.abs(ref.astype(int) - ours.astype(int))
        worst = max(worst, int(diff.max()))
        print(f"{d}: {100.0 * (diff == 0).mean():.3f}% of bytes equal, max diff {diff.max()}, "
              f"mean abs diff {diff.mean():.5f}")
    return 0 if worst <= 1 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
