#!/usr/bin/env python3
"""Reference for the recorder-reader benchmark: a plain-Python reader of CARLA recorder files.

Walks every packet (u8 id, u32 size) of each file given and decodes what the Rust reader decodes
for frames, positions, traffic lights, vehicle controls, kinematics and bounding boxes, with
`struct.iter_unpack`; prints frames read and MB/s (best of 3). Used by
`cargo bench -p priboot-carla-log` for a side-by-side number.
"""
import struct
import sys
import time

RECORD = {6: "<I6f", 7: "<I?fB", 8: "<I3f?i", 12: "<I6f", 13: "<I6f"}


def read_file(path):
    with open(path, "rb") as f:
        data = f.read()
    pos = 2
    (n,) = struct.unpack_from("<H", data, pos)
    pos += 2 + n + 8
    (n,) = struct.unpack_from("<H", data, pos)
    pos += 2 + n
    frames = 0
    records = 0
    end = len(data)
    while pos + 5 <= end:
        pid, size = struct.unpack_from("<BI", data, pos)
        pos += 5
        if pos + size > end:
            raise ValueError(f"{path}: truncated at byte {pos - 5}")
        if pid == 0:
            struct.unpack_from("<Qdd", data, pos)
            frames += 1
        elif pid in RECORD:
            payload = data[pos + 2 : pos + size]
            for rec in struct.iter_unpack(RECORD[pid], payload):
                records += 1
        pos += size
    return frames, len(data)


def main():
    files = sys.argv[1:]
    best = None
    for _ in range(3):
        start = time.perf_counter()
        total_bytes = 0
        total_frames = 0
        for f in files:
            frames, n = read_file(f)
            total_frames += frames
            total_bytes += n
        secs = time.perf_counter() - start
        best = secs if best is None else min(best, secs)
    print(f"python reference: {total_bytes / 1e6:.2f} MB, {total_frames} frames, best {best:.3f} s = {total_bytes / 1e6 / best:.0f} MB/s")


if __name__ == "__main__":
    main()
