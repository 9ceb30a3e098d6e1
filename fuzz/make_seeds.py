#!/usr/bin/env python3
"""Writes fuzzing seeds from the real recorder logs into fuzz/corpus/read_log (git-ignored).

Each seed is a short valid recording: the log's header, its first frame (every spawn) and three
frames from the middle, a few kilobytes that hold every packet kind of the recording. The real
files stay where they are; nothing here is committed.
"""
import os
import struct
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
LOGS = os.path.join(HERE, "..", "..", "shared", "data", "carla_logs")
OUT = os.path.join(HERE, "corpus", "read_log")


def frames(data):
    """(header_len, [(start, end)]) of each frame, by walking packet headers."""
    pos = 2
    (n,) = struct.unpack_from("<H", data, pos)
    pos += 2 + n + 8
    (n,) = struct.unpack_from("<H", data, pos)
    pos += 2 + n
    header_len, out, start = pos, [], None
    while pos + 5 <= len(data):
        pid, size = struct.unpack_from("<BI", data, pos)
        if pid == 0:
            start = pos
        pos += 5 + size
        if pid == 1:
            out.append((start, pos))
    return header_len, out


def main():
    logs = sys.argv[1] if len(sys.argv) > 1 else LOGS
    os.makedirs(OUT, exist_ok=True)
    for name in sorted(os.listdir(logs)):
        if not name.endswith(".log"):
            continue
        with open(os.path.join(logs, name), "rb") as f:
            data = f.read()
        header_len, fr = frames(data)
        mid = len(fr) // 2
        seed = data[:header_len] + b"".join(data[a:b] for a, b in [fr[0], fr[mid], fr[mid + 1], fr[mid + 2]])
        with open(os.path.join(OUT, name + ".seed"), "wb") as f:
            f.write(seed)
        print(f"{name}: seed of {len(seed)} bytes")


if __name__ == "__main__":
    main()
