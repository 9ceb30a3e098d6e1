//! Hand-built recordings: packets of newer releases (0.9.14/0.9.15 ids), unknown ids skipped by
//! size, world-state bookkeeping, and precise error offsets.

use priboot_carla_log::*;

/// Writes recorder bytes the way CARLA lays them out (little endian, u16-length strings).
#[derive(Default)]
struct Writer {
    out: Vec<u8>,
}

impl Writer {
    fn header(map: &str) -> Self {
        let mut w = Writer::default();
        w.out.extend_from_slice(&1u16.to_le_bytes());
        w.string(MAGIC);
        w.out.extend_from_slice(&1_700_000_000i64.to_le_bytes());
        w.string(map);
        w
    }
    fn string(&mut self, s: &str) {
        self.out.extend_from_slice(&(s.len() as u16).to_le_bytes());
        self.out.extend_from_slice(s.as_bytes());
    }
    fn packet(&mut self, id: u8, payload: &[u8]) {
        self.out.push(id);
        self.out
            .extend_from_slice(&(payload.len() as u32).to_le_bytes());
        self.out.extend_from_slice(payload);
    }
    fn frame_start(&mut self, id: u64, delta: f64, elapsed: f64) {
        let mut p = Vec::new();
        p.extend_from_slice(&id.to_le_bytes());
        p.extend_from_slice(&delta.to_le_bytes());
        p.extend_from_slice(&elapsed.to_le_bytes());
        self.packet(0, &p);
    }
    fn frame_end(&mut self) {
        self.packet(1, &[]);
    }
}

fn records(n: u16, body: &[u8]) -> Vec<u8> {
    let mut p = n.to_le_bytes().to_vec();
    p.extend_from_slice(body);
    p
}

fn f32s(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

fn actor_add(id: u32, kind: u8, loc_cm: [f32; 3], bp: &str, attrs: &[(&str, &str)]) -> Vec<u8> {
    let mut w = Writer::default();
    w.out.extend_from_slice(&id.to_le_bytes());
    w.out.push(kind);
    w.out.extend(f32s(&loc_cm));
    w.out.extend(f32s(&[0.0, 0.0, 90.0]));
    w.out.extend_from_slice(&7u32.to_le_bytes());
    w.string(bp);
    w.out.extend_from_slice(&(attrs.len() as u16).to_le_bytes());
    for (k, v) in attrs {
        w.out.push(3);
        w.string(k);
        w.string(v);
    }
    w.out
}

fn position(id: u32, loc_cm: [f32; 3], yaw: f32) -> Vec<u8> {
    let mut p = id.to_le_bytes().to_vec();
    p.extend(f32s(&loc_cm));
    p.extend(f32s(&[0.0, 0.0, yaw]));
    p
}

/// Two frames: hero spawns with a walker; then 0.9.15 packets, an unknown id, the walker dies.
fn sample() -> Vec<u8> {
    let mut w = Writer::header("Town10HD_Opt");
    w.frame_start(1, 0.0, 0.0);
    let mut adds = actor_add(
        10,
        1,
        [100.0, -250.0, 30.0],
        "vehicle.tesla.model3",
        &[("role_name", "hero")],
    );
    adds.extend(actor_add(
        11,
        2,
        [0.0, 0.0, 0.0],
        "walker.pedestrian.0001",
        &[],
    ));
    w.packet(2, &records(2, &adds));
    w.packet(6, &records(1, &position(10, [100.0, -250.0, 30.0], 90.0)));
    let mut walk = 11u32.to_le_bytes().to_vec();
    walk.extend(f32s(&[140.0])); // cm/s, as UE's walker control keeps it
    w.packet(9, &records(1, &walk));
    w.frame_end();

    w.frame_start(2, 0.05, 0.05);
    w.packet(20, &0.125f64.to_le_bytes()); // visual time (0.9.14+)
    w.packet(18, &99u64.to_le_bytes()); // frame counter
    w.packet(200, &[1, 2, 3, 4, 5]); // unknown to every release: skipped by size
    w.packet(3, &records(1, &11u32.to_le_bytes()));
    w.packet(6, &records(1, &position(10, [150.0, -250.0, 30.0], 45.0)));
    let mut kin = 10u32.to_le_bytes().to_vec();
    kin.extend(f32s(&[1.0, 0.0, 0.0, 0.0, 0.0, 5.0]));
    w.packet(12, &records(1, &kin));
    let mut bb = 10u32.to_le_bytes().to_vec();
    bb.extend(f32s(&[0.0, 0.0, 70.0, 240.0, 100.0, 75.0]));
    w.packet(13, &records(1, &bb));
    let mut light = 10u32.to_le_bytes().to_vec();
    light
        .extend_from_slice(&(VehicleLightFlags::BRAKE | VehicleLightFlags::LOW_BEAM).to_le_bytes());
    w.packet(10, &records(1, &light));
    let mut biker = 10u32.to_le_bytes().to_vec();
    biker.extend(f32s(&[3.0, 0.5]));
    w.packet(23, &records(1, &biker));
    let mut coll = 0u32.to_le_bytes().to_vec();
    coll.extend_from_slice(&10u32.to_le_bytes());
    coll.extend_from_slice(&u32::MAX.to_le_bytes());
    coll.extend_from_slice(&[1, 0]);
    w.packet(5, &records(1, &coll));
    w.packet(22, &records(0, &[])); // wheel animation: not decoded, skipped
    w.frame_end();
    w.out
}

#[test]
fn newer_packets_unknown_ids_and_world_state() {
    let bytes = sample();
    let mut reader = LogReader::new(bytes.as_slice()).unwrap();
    assert_eq!(reader.header().map, "Town10HD_Opt");
    let mut world = WorldState::new();
    let mut evidence = VersionEvidence::default();
    let mut frame = Frame::default();

    assert!(reader.read_frame(&mut frame).unwrap());
    world.apply(&frame);
    evidence.observe(&frame);
    assert_eq!(world.len(), 2);
    let hero = world.hero().unwrap();
    assert_eq!(hero.id, 10);
    assert_eq!(
        hero.location_m,
        Vec3 {
            x: 1.0,
            y: -2.5,
            z: 0.3
        }
    );

    assert!(reader.read_frame(&mut frame).unwrap());
    world.apply(&frame);
    evidence.observe(&frame);
    assert_eq!(frame.visual_time_s, Some(0.125));
    assert_eq!(frame.frame_counter, Some(99));
    assert_eq!(
        frame
            .skipped
            .iter()
            .map(|s| (s.id, s.size))
            .collect::<Vec<_>>(),
        vec![(200, 5), (22, 2)]
    );
    assert_eq!(frame.biker_animations.len(), 1);
    assert_eq!(world.len(), 1, "walker deleted");
    let hero = world.hero().unwrap();
    assert_eq!(hero.location_m.x, 1.5);
    assert_eq!(hero.rotation.yaw_deg, 45.0);
    assert_eq!(hero.speed_mps(), Some(1.0));
    assert_eq!(
        hero.bounding_box.unwrap().extent_m,
        Vec3 {
            x: 2.4,
            y: 1.0,
            z: 0.75
        }
    );
    let lights = hero.lights.unwrap();
    assert!(lights.has(VehicleLightFlags::BRAKE) && !lights.has(VehicleLightFlags::REVERSE));
    assert_eq!(world.collisions.len(), 1);
    assert!(world.collisions[0].actor1_is_hero && world.collisions[0].actor2 == u32::MAX);

    assert!(!reader.read_frame(&mut frame).unwrap(), "clean end");
    let g = evidence.guess();
    assert_eq!(g.range(), "0.9.15 or later", "{:?}", g.reasons);
}

#[test]
fn record_size_mismatch_names_packet_offset_and_frame() {
    let mut bytes = sample();
    // Make frame 2's position packet claim two records while holding one.
    let needle = {
        let mut n = vec![6u8];
        n.extend_from_slice(&30u32.to_le_bytes());
        n.extend_from_slice(&1u16.to_le_bytes());
        n.extend(position(10, [150.0, -250.0, 30.0], 45.0));
        n
    };
    let at = bytes
        .windows(needle.len())
        .position(|w| w == needle.as_slice())
        .unwrap();
    bytes[at + 5] = 2;
    let mut frames = LogReader::new(bytes.as_slice()).unwrap().frames();
    assert!(frames.next().unwrap().is_ok());
    let err = frames.next().unwrap().unwrap_err();
    assert_eq!(err.offset(), at as u64 + 5);
    assert_eq!(
        err.place(),
        Some(Place::Frame {
            index: 1,
            id: Some(2)
        })
    );
    let text = err.to_string();
    assert!(
        text.contains("position (6)") && text.contains("frame #1"),
        "{text}"
    );
    assert!(frames.next().is_none(), "the iterator ends after an error");
}

#[test]
fn not_a_recorder_file() {
    let err = LogReader::new(&b"\x01\x00\x05\x00hello"[..]).err().unwrap();
    assert!(matches!(
        err,
        LogError::Format {
            problem: Problem::BadMagic { .. },
            place: Place::Header,
            offset: 2
        }
    ));
    let err = LogReader::new(&b""[..]).err().unwrap();
    assert!(err.is_truncation());
}

#[test]
fn huge_size_field_is_an_error_without_allocating() {
    let mut w = Writer::header("Town01");
    w.frame_start(1, 0.0, 0.0);
    w.out.push(6);
    w.out.extend_from_slice(&u32::MAX.to_le_bytes());
    w.out.extend_from_slice(&[0; 16]);
    for len in [Some(w.out.len() as u64), None] {
        let mut r = LogReader::with_len(w.out.as_slice(), len).unwrap();
        let err = r.read_frame(&mut Frame::default()).unwrap_err();
        assert!(err.is_truncation(), "{err}");
        // Header 2 + 16 + 8 + 8 bytes, then the 29-byte frame start: the bad packet is at 63.
        assert_eq!(err.offset(), 34 + 29, "{err}");
    }
}

#[test]
fn frame_without_end_and_nested_start() {
    let mut w = Writer::header("Town01");
    w.frame_start(1, 0.0, 0.0);
    w.frame_end();
    w.frame_start(2, 0.05, 0.05);
    let truncated = w.out.clone();
    w.frame_start(3, 0.05, 0.1);
    let mut r = LogReader::new(truncated.as_slice()).unwrap();
    assert!(r.read_frame(&mut Frame::default()).unwrap());
    let err = r.read_frame(&mut Frame::default()).unwrap_err();
    assert!(
        err.is_truncation() && err.to_string().contains("no frame-end"),
        "{err}"
    );
    let mut r = LogReader::new(w.out.as_slice()).unwrap();
    assert!(r.read_frame(&mut Frame::default()).unwrap());
    let err = r.read_frame(&mut Frame::default()).unwrap_err();
    assert!(
        matches!(
            err,
            LogError::Format {
                problem: Problem::NestedFrameStart,
                ..
            }
        ),
        "{err}"
    );
}
