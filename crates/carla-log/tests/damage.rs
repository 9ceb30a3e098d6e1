//! Damaged input: the real logs truncated at many offsets, bytes flipped, and a deterministic
//! mutation fuzzer. The reader must return complete frames, then (at the damage) an error
//! naming the offset and frame, and never panic. Sizes are kept moderate so the debug-build
//! suite stays fast; `fuzz/` holds the cargo-fuzz target for long runs.

use priboot_carla_log::*;
use std::path::PathBuf;

const FILES: [&str; 4] = [
    "DistanceToLaneCenter_0.9.10.log",
    "DistanceBetweenVehicles_0.9.10.log",
    "DistanceToLaneCenter_0.9.13.log",
    "DistanceBetweenVehicles_0.9.13.log",
];

fn read_log(name: &str) -> Vec<u8> {
    let p = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/carla_logs"
    ))
    .join(name);
    std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// What identifies a frame for comparison.
#[derive(Debug, Clone, PartialEq)]
struct Sig {
    id: u64,
    offset: u64,
    byte_len: u64,
    positions: usize,
    adds: usize,
}

fn sig(f: &Frame) -> Sig {
    Sig {
        id: f.id,
        offset: f.offset,
        byte_len: f.byte_len,
        positions: f.positions.len(),
        adds: f.actors_added.len(),
    }
}

/// Reads everything; returns the frames and the error that stopped the read, if any.
fn read_all(bytes: &[u8], known_len: bool) -> (Vec<Sig>, Option<LogError>) {
    let len = known_len.then_some(bytes.len() as u64);
    let mut reader = match LogReader::with_len(bytes, len) {
        Ok(r) => r,
        Err(e) => return (Vec::new(), Some(e)),
    };
    let mut frame = Frame::default();
    let mut out = Vec::new();
    loop {
        match reader.read_frame(&mut frame) {
            Ok(true) => out.push(sig(&frame)),
            Ok(false) => return (out, None),
            Err(e) => {
                // After an error the reader stays stopped.
                assert!(!reader.read_frame(&mut frame).unwrap());
                return (out, Some(e));
            }
        }
    }
}

/// A short valid file from a real one: its header, its first frame (all the spawns) and three
/// frames from the middle, so every packet kind of the recording is in a few kilobytes.
fn window(bytes: &[u8]) -> Vec<u8> {
    let (frames, err) = read_all(bytes, true);
    assert!(err.is_none());
    let header_len = frames[0].offset as usize;
    let mut out = bytes[..header_len].to_vec();
    let mid = frames.len() / 2;
    for f in [&frames[0], &frames[mid], &frames[mid + 1], &frames[mid + 2]] {
        out.extend_from_slice(&bytes[f.offset as usize..(f.offset + f.byte_len) as usize]);
    }
    out
}

/// Checks the contract for a truncated copy of `full` at `cut` bytes.
fn check_truncated(full: &[u8], reference: &[Sig], cut: usize, known_len: bool) {
    let (frames, err) = read_all(&full[..cut], known_len);
    let complete = reference
        .iter()
        .take_while(|f| (f.offset + f.byte_len) as usize <= cut)
        .count();
    assert_eq!(frames.as_slice(), &reference[..complete], "cut {cut}");
    let at_boundary = cut >= reference[0].offset as usize
        && (complete == 0 && cut == reference[0].offset as usize
            || complete > 0
                && (reference[complete - 1].offset + reference[complete - 1].byte_len) as usize
                    == cut);
    match err {
        None => assert!(
            at_boundary,
            "cut {cut}: a cut inside a frame must be an error"
        ),
        Some(e) => {
            assert!(!at_boundary, "cut {cut}: clean cut reported as {e}");
            assert!(e.is_truncation(), "cut {cut}: {e}");
            assert!(e.offset() <= cut as u64, "cut {cut}: {e}");
            match e.place() {
                Some(Place::Frame { index, .. }) => {
                    assert_eq!(index, complete as u64, "cut {cut}: {e}");
                    assert!(e.offset() >= reference[complete].offset, "cut {cut}: {e}");
                }
                Some(Place::Header) => assert!(cut < reference[0].offset as usize),
                None => panic!("cut {cut}: {e}"),
            }
            let text = e.to_string();
            assert!(text.starts_with(&format!("byte {}", e.offset())), "{text}");
        }
    }
}

#[test]
fn truncated_windows_at_every_few_bytes() {
    for name in FILES {
        let w = window(&read_log(name));
        let (reference, err) = read_all(&w, true);
        assert!(err.is_none() && reference.len() == 4);
        let header_len = reference[0].offset as usize;
        // Every byte through the header and the first packets, then every 89th byte.
        let cuts = (0..header_len + 64).chain((header_len + 64..w.len()).step_by(89));
        for (i, cut) in cuts.enumerate() {
            check_truncated(&w, &reference, cut, i % 2 == 0);
        }
        // Both sides of every frame boundary.
        for f in &reference {
            let end = (f.offset + f.byte_len) as usize;
            for cut in [end - 1, end, (end + 1).min(w.len())] {
                check_truncated(&w, &reference, cut, true);
                check_truncated(&w, &reference, cut, false);
            }
        }
    }
}

#[test]
fn real_logs_truncated_at_spread_offsets() {
    for (k, name) in FILES.iter().enumerate() {
        let full = read_log(name);
        let (reference, err) = read_all(&full, true);
        assert!(err.is_none());
        // Fewer cuts for the bigger files keep the debug build quick.
        let cuts = [6, 4, 3, 2][k];
        for i in 1..=cuts {
            let cut = (full.len() as u64 * i / (cuts + 1) + i * 7) as usize;
            check_truncated(&full, &reference, cut, i % 2 == 1);
        }
    }
}

/// xorshift64*: deterministic, seedable, no dependency.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// One random change of the kinds that damage files: bit flips, overwritten bytes, size
/// fields set to extremes, inserted or deleted bytes, duplicated ranges.
fn mutate(rng: &mut Rng, data: &mut Vec<u8>) {
    let len = data.len();
    match rng.below(7) {
        0 => {
            let i = rng.below(len);
            data[i] ^= 1 << rng.below(8);
        }
        1 => {
            let i = rng.below(len);
            data[i] = rng.next() as u8;
        }
        2 => {
            let i = rng.below(len.saturating_sub(4));
            let v: u32 = [
                0,
                1,
                2,
                0xFFFF,
                0x1_0000,
                u32::MAX,
                u32::MAX - 4,
                len as u32,
            ][rng.below(8)];
            data[i..i + 4].copy_from_slice(&v.to_le_bytes());
        }
        3 => {
            let i = rng.below(len);
            let n = 1 + rng.below(8);
            let junk: Vec<u8> = (0..n).map(|_| rng.next() as u8).collect();
            data.splice(i..i, junk);
        }
        4 => {
            let i = rng.below(len);
            let n = (1 + rng.below(32)).min(len - i);
            data.drain(i..i + n);
        }
        5 => {
            let i = rng.below(len);
            let n = (1 + rng.below(64)).min(len - i);
            let copy = data[i..i + n].to_vec();
            let j = rng.below(data.len());
            data.splice(j..j, copy);
        }
        _ => {
            // A packet-id byte where packets start: ids unknown or out of place.
            let i = rng.below(len);
            data[i] = [0, 1, 2, 24, 99, 255][rng.below(6)];
        }
    }
}

#[test]
fn flipped_bytes_and_mutations_never_panic() {
    let mut rng = Rng(0x5EED_CA71_A106);
    let mut errors = 0;
    let mut runs = 0;
    for name in FILES {
        let w = window(&read_log(name));
        let (reference, _) = read_all(&w, true);
        for round in 0..250 {
            let mut data = w.clone();
            let n = 1 + rng.below(4);
            for _ in 0..n {
                if data.is_empty() {
                    break;
                }
                mutate(&mut rng, &mut data);
            }
            let first_diff = w
                .iter()
                .zip(&data)
                .position(|(a, b)| a != b)
                .unwrap_or(w.len().min(data.len()));
            let known = round % 2 == 0;
            let (frames, err) = read_all(&data, known);
            runs += 1;
            // Frames wholly before the first changed byte are read exactly as before.
            for (got, want) in frames.iter().zip(&reference) {
                if (want.offset + want.byte_len) as usize > first_diff {
                    break;
                }
                assert_eq!(got, want, "{name} round {round}");
            }
            if let Some(e) = err {
                errors += 1;
                assert!(e.offset() <= data.len() as u64, "{name} round {round}: {e}");
                if let Some(Place::Frame { index, .. }) = e.place() {
                    assert_eq!(index, frames.len() as u64, "{name} round {round}: {e}");
                }
            }
        }
    }
    // Most mutations must be caught (the rest hit float values and are undetectable).
    assert!(errors * 3 > runs, "{errors} of {runs} mutations reported");
}
