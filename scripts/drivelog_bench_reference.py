#!/usr/bin/env python3
"""Reference for `cargo bench -p priboot-drivelog`: reads a priboot driving log with msgpack +
zstandard (what a Python data loader would do) and times it (best of 3); then re-encodes the
frames as per-frame gzip-compressed JSON (the common one-annotation-file-per-frame layout) to
compare sizes. Usage: drivelog_bench_reference.py FILE.pdl"""
import gzip
import json
import struct
import sys
import time
import zlib

import msgpack
import zstandard


def read(path):
    data = open(path, "rb").read()
    assert data[:8] == b"PRIBDLOG", "not a driving log"
    (json_len,) = struct.unpack_from("<I", data, 12)
    at = 16 + json_len + 4
    header = json.loads(data[16:16 + json_len])
    dctx = zstandard.ZstdDecompressor()
    frames = []
    while data[at:at + 4] == b"DLBK":
        n, raw_len, comp_len, crc = struct.unpack_from("<IIII", data, at + 4)
        comp = data[at + 20:at + 20 + comp_len]
        assert zlib.crc32(comp) == crc, "checksum"
        u = msgpack.Unpacker(raw=False)
        u.feed(dctx.decompress(comp, max_output_size=raw_len))
        frames.extend(u)
        at += 20 + comp_len
    assert data[at:at + 4] == b"DLEN"
    return header, frames, len(data)


def main():
    path = sys.argv[1]
    best = float("inf")
    for _ in range(3):
        t = time.perf_counter()
        header, frames, size = read(path)
        best = min(best, time.perf_counter() - t)
    n = len(frames)
    print(f"python read (msgpack+zstandard): {n / best:>9.0f} frames/s  ({best:.3f} s)")
    gz = sum(len(gzip.compress(json.dumps(f).encode(), compresslevel=6)) for f in frames)
    print(f"per-frame gzip JSON of the same frames: {gz / n:.0f} B/frame (priboot: {size / n:.0f} B/frame)")


if __name__ == "__main__":
    main()
