//! Bytes per frame of the driving-log format on synthetic traffic (docs/drivelog.md):
//! `cargo run --release -p priboot-drivelog --example bytes_per_frame [LEVEL [BLOCK_FRAMES]]`.

use priboot_drivelog::{synth, DriveLogWriter};

fn main() {
    let frames = 1200u64; // one minute at 20 Hz
    let h = synth::header(2000);
    println!("actors  bytes/frame  ({frames} frames)   raw msgpack/frame");
    let level: i32 = std::env::args()
        .nth(1)
        .map(|a| a.parse().expect("zstd level"))
        .unwrap_or(3);
    let block: usize = std::env::args()
        .nth(2)
        .map(|a| a.parse().expect("block frames"))
        .unwrap_or(20);
    println!("zstd level {level}, {block}-frame blocks");
    for n in [0usize, 10, 50, 100] {
        let mut w = DriveLogWriter::new(Vec::new(), &h, "mem")
            .unwrap()
            .with_level(level)
            .with_block_frames(block);
        let mut raw = 0usize;
        for k in 0..frames {
            let f = synth::frame(&h, k, n);
            raw += rmp_serde::to_vec_named(&f.snapshot).unwrap().len();
            w.write(&f).unwrap();
        }
        let header_bytes = {
            let w0 = DriveLogWriter::new(Vec::new(), &h, "mem").unwrap();
            w0.bytes_written()
        };
        let total = w.finish().unwrap().len() as u64;
        println!(
            "{n:>6}  {:>11.0}  (file {total} B, header {header_bytes} B)   {:>8.0}",
            (total - header_bytes) as f64 / frames as f64,
            raw as f64 / frames as f64
        );
    }
}
