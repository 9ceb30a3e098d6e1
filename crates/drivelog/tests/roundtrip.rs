//! Round trip and damage: a log written then read gives identical frames; a truncated or
//! corrupted log gives an error naming the file and frame, and the frames before it read.

use priboot_drivelog::synth;
use priboot_drivelog::{DriveFrame, DriveLogError, DriveLogReader, DriveLogWriter, Place, Problem};
use priboot_snapshot::Vec3;

const NAME: &str = "mem.pdl";

fn frames(n_frames: u64, n_actors: usize) -> (priboot_drivelog::LogHeader, Vec<DriveFrame>) {
    let h = synth::header(600);
    let f = (0..n_frames)
        .map(|k| synth::frame(&h, k, n_actors))
        .collect();
    (h, f)
}

fn write(h: &priboot_drivelog::LogHeader, frames: &[DriveFrame]) -> Vec<u8> {
    let mut w = DriveLogWriter::new(Vec::new(), h, NAME).unwrap();
    for f in frames {
        w.write(f).unwrap();
    }
    w.finish().unwrap()
}

fn read(bytes: &[u8]) -> (Vec<DriveFrame>, Option<DriveLogError>) {
    let mut r = DriveLogReader::new(bytes, NAME, Some(bytes.len() as u64)).unwrap();
    let mut got = Vec::new();
    loop {
        match r.next_frame() {
            Ok(Some(f)) => got.push(f),
            Ok(None) => return (got, None),
            Err(e) => {
                // The reader stops after an error.
                assert!(r.next_frame().unwrap().is_none());
                return (got, Some(e));
            }
        }
    }
}

#[test]
fn written_then_read_is_identical() {
    let (h, mut fs) = frames(130, 12);
    // A route that is not a slice of the header's (stored inline) and an empty one.
    fs[5].snapshot.route = vec![Vec3::new(1.5, -2.25, 0.125), Vec3::new(1e-300, 3.0, -7.0)];
    fs[6].snapshot.route.clear();
    fs[7].measurements.speed_limit_kmh = None;
    fs[7].measurements.target_point = None;
    let bytes = write(&h, &fs);
    let mut r = DriveLogReader::new(&bytes[..], NAME, None).unwrap();
    assert_eq!(r.header(), &h);
    assert_eq!(r.version(), 1);
    let got = r.read_all().unwrap();
    assert_eq!(got.len(), fs.len());
    for (a, b) in got.iter().zip(&fs) {
        assert_eq!(a, b, "frame {}", b.snapshot.frame);
    }
    assert!(got[33].events.len() == 1 && got[7].snapshot.stop_zone.is_some());
}

#[test]
fn routes_are_stored_as_slices_of_the_header_route() {
    let (h, fs) = frames(40, 0);
    let with_route = write(&h, &fs);
    let mut bare = fs.clone();
    for f in &mut bare {
        f.snapshot.route.clear();
    }
    let without = write(&h, &bare);
    // 50 route points a frame inline would cost far more than the two integers of a slice.
    assert!(
        with_route.len() < without.len() + 40 * 20,
        "{} vs {}",
        with_route.len(),
        without.len()
    );
}

#[test]
fn truncated_log_keeps_the_blocks_before_the_cut() {
    let (h, fs) = frames(100, 5);
    let bytes = write(&h, &fs);
    // Cut inside the third block: 40 frames survive.
    let full = read(&bytes).0;
    assert_eq!(full.len(), 100);
    let block_starts = block_offsets(&bytes);
    assert_eq!(block_starts.len(), 5);
    let cut = block_starts[2] + 30;
    let (got, err) = read(&bytes[..cut]);
    assert_eq!(got.len(), 40);
    assert_eq!(got, fs[..40]);
    let err = err.expect("an error");
    assert!(err.is_truncation(), "{err}");
    let msg = err.to_string();
    assert!(msg.starts_with("mem.pdl: "), "{msg}");
    assert!(msg.contains("block #2 (from frame #40)"), "{msg}");
    // Cut exactly between blocks: the end marker is missing.
    let (got, err) = read(&bytes[..block_starts[3]]);
    assert_eq!(got.len(), 60);
    let msg = err.unwrap().to_string();
    assert!(
        msg.contains("without the end marker after 60 complete frames"),
        "{msg}"
    );
    // Cut inside the header.
    let e = DriveLogReader::new(&bytes[..10], NAME, None).err().unwrap();
    assert!(e.to_string().contains("header") && e.is_truncation(), "{e}");
}

#[test]
fn corrupted_block_is_reported_and_earlier_frames_stay() {
    let (h, fs) = frames(100, 5);
    let mut bytes = write(&h, &fs);
    let starts = block_offsets(&bytes);
    bytes[starts[3] + 40] ^= 0x5a;
    let (got, err) = read(&bytes);
    assert_eq!(got, fs[..60]);
    let err = err.unwrap();
    assert_eq!(
        err.place(),
        Some(Place::Block {
            block: 3,
            first_frame: 60
        })
    );
    assert!(matches!(
        err,
        DriveLogError::Format {
            problem: Problem::Checksum { .. },
            ..
        }
    ));
    assert!(err.to_string().contains("mem.pdl"), "{err}");
}

#[test]
fn bad_record_names_its_frame_and_keeps_the_frames_before_it() {
    // A block whose third record is not a frame record: the writer's own layout with a
    // hand-made payload (valid zstd, valid CRC).
    let (h, fs) = frames(2, 1);
    let good = write(&h, &fs[..2]);
    let starts = block_offsets(&good);
    let head_end = starts[0];
    let block = &good[starts[0]..good.len() - 16];
    let raw_len = u32::from_le_bytes(block[8..12].try_into().unwrap()) as usize;
    let mut raw = zstd::bulk::decompress(&block[20..], raw_len).unwrap();
    raw.extend_from_slice(&[0x93, 1, 2, 3]); // msgpack [1, 2, 3]
    let comp = zstd::bulk::compress(&raw, 3).unwrap();
    let mut bytes = good[..head_end].to_vec();
    bytes.extend_from_slice(b"DLBK");
    bytes.extend_from_slice(&3u32.to_le_bytes());
    bytes.extend_from_slice(&(raw.len() as u32).to_le_bytes());
    bytes.extend_from_slice(&(comp.len() as u32).to_le_bytes());
    bytes.extend_from_slice(&crc32fast::hash(&comp).to_le_bytes());
    bytes.extend_from_slice(&comp);
    let (got, err) = read(&bytes);
    assert_eq!(got, fs[..2]);
    let err = err.unwrap();
    assert_eq!(
        err.place(),
        Some(Place::Frame { block: 0, frame: 2 }),
        "{err}"
    );
    assert!(err.to_string().contains("frame #2"), "{err}");
}

#[test]
fn not_a_log_is_refused() {
    let e = DriveLogReader::new(&b"CARLA_RECORDER and more bytes"[..], "x.log", None)
        .err()
        .unwrap();
    assert!(e.to_string().contains("not a priboot driving log"), "{e}");
    let (h, fs) = frames(1, 0);
    let mut bytes = write(&h, &fs);
    bytes[8] = 9; // version 9
    let e = DriveLogReader::new(&bytes[..], NAME, None).err().unwrap();
    assert!(e.to_string().contains("format version 9"), "{e}");
}

#[test]
fn damaged_size_field_does_not_allocate_wildly() {
    let (h, fs) = frames(30, 1);
    let mut bytes = write(&h, &fs);
    let starts = block_offsets(&bytes);
    // Compressed length of block 1 set to 4 GiB - 1.
    bytes[starts[1] + 12..starts[1] + 16].copy_from_slice(&u32::MAX.to_le_bytes());
    let (got, err) = read(&bytes);
    assert_eq!(got.len(), 20);
    assert!(err.unwrap().to_string().contains("block #1"));
}

/// Byte offsets of the block tags, from the header's length and each block's sizes.
fn block_offsets(bytes: &[u8]) -> Vec<usize> {
    let json_len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let mut at = 16 + json_len + 4;
    let mut v = Vec::new();
    while &bytes[at..at + 4] == b"DLBK" {
        v.push(at);
        let comp = u32::from_le_bytes(bytes[at + 12..at + 16].try_into().unwrap()) as usize;
        at += 20 + comp;
    }
    assert_eq!(&bytes[at..at + 4], b"DLEN");
    v
}

#[test]
fn every_cut_and_every_flipped_byte_gives_a_prefix_and_an_error() {
    let (h, fs) = frames(45, 2);
    let mut small = h.clone();
    small.route.truncate(60);
    let fs: Vec<DriveFrame> = fs
        .into_iter()
        .map(|mut f| {
            f.snapshot.route.retain(|p| p.x < 160.0);
            f
        })
        .collect();
    let bytes = write(&small, &fs);
    let step = (bytes.len() / 400).max(1);
    for cut in (0..bytes.len()).step_by(step) {
        match DriveLogReader::new(&bytes[..cut], NAME, Some(cut as u64)) {
            Err(e) => assert!(e.is_truncation(), "cut {cut}: {e}"),
            Ok(mut r) => {
                let mut n = 0;
                loop {
                    match r.next_frame() {
                        Ok(Some(f)) => {
                            assert_eq!(f, fs[n], "cut {cut}");
                            n += 1;
                        }
                        Ok(None) => panic!("cut {cut}: a cut log read as complete"),
                        Err(e) => {
                            assert!(e.is_truncation(), "cut {cut}: {e}");
                            break;
                        }
                    }
                }
            }
        }
    }
    for at in (0..bytes.len()).step_by(step).chain(0..40) {
        let mut bad = bytes.clone();
        bad[at] ^= 0x40;
        let (got, err) = match DriveLogReader::new(&bad[..], NAME, Some(bad.len() as u64)) {
            Err(_) => continue,
            Ok(mut r) => {
                let mut got = Vec::new();
                let err = loop {
                    match r.next_frame() {
                        Ok(Some(f)) => got.push(f),
                        Ok(None) => break None,
                        Err(e) => break Some(e),
                    }
                };
                (got, err)
            }
        };
        assert!(err.is_some(), "flip at {at} went unnoticed");
        assert_eq!(got, fs[..got.len()], "flip at {at}");
    }
}

#[test]
fn bytes_after_the_last_record_of_a_block_are_an_error() {
    let (h, fs) = frames(2, 1);
    let good = write(&h, &fs);
    let starts = block_offsets(&good);
    let block = &good[starts[0]..good.len() - 16];
    let raw_len = u32::from_le_bytes(block[8..12].try_into().unwrap()) as usize;
    let mut raw = zstd::bulk::decompress(&block[20..], raw_len).unwrap();
    raw.push(0xc0); // msgpack nil
    let comp = zstd::bulk::compress(&raw, 3).unwrap();
    let mut bytes = good[..starts[0]].to_vec();
    bytes.extend_from_slice(b"DLBK");
    bytes.extend_from_slice(&2u32.to_le_bytes());
    bytes.extend_from_slice(&(raw.len() as u32).to_le_bytes());
    bytes.extend_from_slice(&(comp.len() as u32).to_le_bytes());
    bytes.extend_from_slice(&crc32fast::hash(&comp).to_le_bytes());
    bytes.extend_from_slice(&comp);
    let (got, err) = read(&bytes);
    assert_eq!(got, fs);
    let err = err.unwrap().to_string();
    assert!(
        err.contains("bytes after the last of its 2 frame records"),
        "{err}"
    );
}

#[test]
fn block_index_gives_random_access_to_frames() {
    let (h, fs) = frames(95, 3);
    let dir = std::env::temp_dir().join(format!("priboot-drivelog-index-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("index.pdl");
    std::fs::write(&path, write(&h, &fs)).unwrap();
    let (blocks, n) = DriveLogReader::block_index(&path).unwrap();
    assert_eq!(n, 95);
    let firsts: Vec<u64> = blocks.iter().map(|b| b.first_frame).collect();
    assert_eq!(firsts, vec![0, 20, 40, 60, 80]);
    assert_eq!(blocks[4].frames, 15);
    let mut r = DriveLogReader::open_at(&path, &blocks[3]).unwrap();
    let got = r.read_all().unwrap();
    assert_eq!(got, fs[60..]);
    // A cut file's index stops with an error naming the block.
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..blocks[2].offset as usize + 10]).unwrap();
    let e = DriveLogReader::block_index(&path).unwrap_err();
    assert!(e.to_string().contains("block #2 (from frame #40)"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}
