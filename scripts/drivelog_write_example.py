#!/usr/bin/env python3
"""Write a priboot driving log (format version 1) from Python, e.g. from CARLA's Python API.

Needs only `msgpack` and `zstandard` (pip install msgpack zstandard). The layout is
documented in docs/drivelog.md; in short:

    header := b"PRIBDLOG" u16:version(1) u16:flags(0) u32:json_len json u32:crc32(json)
    block  := b"DLBK" u32:frames u32:raw_len u32:zstd_len u32:crc32(zstd) zstd
    end    := b"DLEN" u64:total_frames u32:crc32(total_frames)

Each block's zstd payload is its frames' MessagePack maps back to back.

    python3 drivelog_write_example.py out.pdl            # a synthetic 3 s log (tested)
    python3 drivelog_write_example.py out.pdl --carla    # record the hero of a running CARLA

Then `priboot log info out.pdl` / `priboot log bev out.pdl --map Town01.xodr ...` read it.
"""
import json
import math
import struct
import sys
import zlib

import msgpack
import zstandard

FORMAT_VERSION = 1
ROAD_OPTION = {"VOID": -1, "LEFT": 1, "RIGHT": 2, "STRAIGHT": 3, "LANEFOLLOW": 4,
               "CHANGELANELEFT": 5, "CHANGELANERIGHT": 6}


class DriveLogWriter:
    """Streams frames into blocks of `block_frames`, each zstd-compressed with a CRC32."""

    def __init__(self, path, header, block_frames=20, level=3):
        self._f = open(path, "wb")
        self._block_frames = block_frames
        self._zstd = zstandard.ZstdCompressor(level=level)
        self._raw = bytearray()
        self._in_block = 0
        self.frames = 0
        meta = json.dumps(header).encode("utf-8")
        self._f.write(b"PRIBDLOG" + struct.pack("<HHI", FORMAT_VERSION, 0, len(meta)))
        self._f.write(meta + struct.pack("<I", zlib.crc32(meta)))

    def write(self, record):
        self._raw += msgpack.packb(record, use_bin_type=True)
        self._in_block += 1
        self.frames += 1
        if self._in_block == self._block_frames:
            self._flush()

    def _flush(self):
        if self._in_block == 0:
            return
        comp = self._zstd.compress(bytes(self._raw))
        self._f.write(b"DLBK" + struct.pack("<IIII", self._in_block, len(self._raw), len(comp),
                                            zlib.crc32(comp)))
        self._f.write(comp)
        self._raw.clear()
        self._in_block = 0

    def close(self):
        """Writes the end marker; without it the log reads as truncated."""
        self._flush()
        total = struct.pack("<Q", self.frames)
        self._f.write(b"DLEN" + total + struct.pack("<I", zlib.crc32(total)))
        self._f.close()


def vec3(x, y, z):
    return {"x": float(x), "y": float(y), "z": float(z)}


def actor(actor_id, cls, type_id, x, y, z, yaw, extent, velocity):
    """One actor. `cls`: Vehicle, EmergencyVehicle, Bicycle, Motorbike, Pedestrian,
    Construction or StaticProp. CARLA world frame, metres, degrees, m/s."""
    return {"id": int(actor_id), "class": cls, "type_id": type_id,
            "pose": {"location": vec3(x, y, z), "yaw_deg": float(yaw), "pitch_deg": 0.0,
                     "roll_deg": 0.0},
            "extent": vec3(*extent), "velocity": vec3(*velocity)}


def frame_record(frame, time_s, ego, actors, route_start, route_len, control, measurements,
                 traffic_lights=(), stop_zone=None, events=()):
    """One frame record. The route ahead is `route_len` points of the header's route from
    `route_start` (or give `route_points` as a list of vec3 instead)."""
    return {"frame": int(frame), "time_s": float(time_s), "ego": ego, "actors": list(actors),
            "traffic_lights": list(traffic_lights), "stop_zone": stop_zone,
            "route_start": int(route_start), "route_len": int(route_len), "route_points": None,
            "control": control, "measurements": measurements, "events": list(events)}


def synthetic(path, seconds=3.0):
    """A straight drive along +x past one parked car and one walker, with a light."""
    route = [{"x": 100.0 + i, "y": 55.5, "z": 0.0, "option": ROAD_OPTION["LANEFOLLOW"]}
             for i in range(200)]
    header = {"town": "Town01", "route_id": "example", "source": "carla-python", "fps": 20.0,
              "agent": "drivelog_write_example", "route": route, "extra": {}}
    w = DriveLogWriter(path, header)
    for k in range(int(seconds * 20)):
        t = k / 20.0
        x = 100.0 + 5.0 * t
        ego = actor(1, "Vehicle", "vehicle.lincoln.mkz_2020", x, 55.5, 0.0, 0.0,
                    (2.44, 1.06, 0.76), (5.0, 0.0, 0.0))
        others = [
            actor(20, "Vehicle", "vehicle.audi.tt", 130.0, 52.0, 0.0, 180.0, (2.1, 1.0, 0.7),
                  (0.0, 0.0, 0.0)),
            actor(21, "Pedestrian", "walker.pedestrian.0003", 120.0, 50.0 + 1.2 * t, 0.0, 90.0,
                  (0.19, 0.19, 0.93), (0.0, 1.2, 0.0)),
        ]
        light = {"id": 30, "pole": vec3(140.0, 59.0, 0.0), "state": "Red" if t < 2 else "Green",
                 "stop_lines": [[vec3(138.0, 54.0, 0.0), vec3(138.0, 57.0, 0.0)]]}
        start = min(int(x - 100.0), len(route))
        control = {"steer": 0.0, "throttle": 0.4, "brake": 0.0, "hand_brake": False,
                   "reverse": False}
        meas = {"speed_mps": 5.0, "speed_limit_kmh": 30.0, "blocked_time_s": 0.0,
                "target_point": [4.0, 0.0], "command": ROAD_OPTION["LANEFOLLOW"]}
        w.write(frame_record(k, t, ego, others, start, min(50, len(route) - start), control,
                             meas, traffic_lights=[light]))
    w.close()
    return w.frames


def from_carla(path, host="localhost", port=2000, seconds=10.0):
    """Records the hero of a running (synchronous, 20 Hz) CARLA world. Not run by the tests."""
    import carla  # noqa: only needed here

    client = carla.Client(host, port)
    world = client.get_world()
    classes = [("police", "EmergencyVehicle"), ("ambulance", "EmergencyVehicle"),
               ("firetruck", "EmergencyVehicle"), ("crossbike", "Bicycle"),
               ("diamondback", "Bicycle"), ("gazelle", "Bicycle"), ("walker.", "Pedestrian"),
               ("vehicle.", "Vehicle"), ("static.prop.constructioncone", "Construction")]

    def to_actor(a):
        tid = a.type_id
        cls = next((c for k, c in classes if k in tid), "StaticProp")
        t, e, v = a.get_transform(), a.bounding_box.extent, a.get_velocity()
        return actor(a.id, cls, tid, t.location.x, t.location.y, t.location.z,
                     t.rotation.yaw, (e.x, e.y, e.z), (v.x, v.y, v.z))

    hero = next(a for a in world.get_actors().filter("vehicle.*")
                if a.attributes.get("role_name") == "hero")
    header = {"town": world.get_map().name.split("/")[-1], "route_id": "", "fps": 20.0,
              "source": "carla-python", "agent": "human", "route": [], "extra": {}}
    w = DriveLogWriter(path, header)
    lights = {"Red": "Red", "Yellow": "Yellow", "Green": "Green", "Off": "Off"}
    for k in range(int(seconds * 20)):
        snap = world.wait_for_tick()
        others = [to_actor(a) for a in world.get_actors()
                  if a.id != hero.id and (a.type_id.startswith(("vehicle.", "walker.", "static.")))]
        tls = [{"id": a.id, "pole": vec3(a.get_location().x, a.get_location().y,
                                         a.get_location().z),
                "state": lights.get(str(a.state), "Unknown"), "stop_lines": []}
               for a in world.get_actors().filter("traffic.traffic_light")]
        c, v = hero.get_control(), hero.get_velocity()
        control = {"steer": c.steer, "throttle": c.throttle, "brake": c.brake,
                   "hand_brake": c.hand_brake, "reverse": c.reverse}
        meas = {"speed_mps": math.hypot(v.x, v.y), "speed_limit_kmh": hero.get_speed_limit(),
                "blocked_time_s": 0.0, "target_point": None, "command": ROAD_OPTION["VOID"]}
        w.write(frame_record(snap.frame, snap.timestamp.elapsed_seconds, to_actor(hero), others,
                             0, 0, control, meas, traffic_lights=tls))
    w.close()
    return w.frames


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    n = from_carla(sys.argv[1]) if "--carla" in sys.argv[2:] else synthetic(sys.argv[1])
    print(f"wrote {n} frames to {sys.argv[1]}")
