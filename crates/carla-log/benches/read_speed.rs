//! Reading speed of the recorder reader on the four real logs: `cargo bench -p priboot-carla-log`.
//! Reads every file in a loop from disk (page cache) with one reused frame, applying frames to
//! a world state too, and prints MB/s and peak RSS (which must not grow with the bytes read).

use priboot_carla_log::{Frame, LogReader, WorldState};
use std::path::PathBuf;
use std::time::Instant;

fn logs_dir() -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/carla_logs"
    ))
}

/// Peak resident set size in KiB from /proc (Linux); 0 elsewhere.
fn peak_rss_kib() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|v| v.parse().ok())
        })
        .unwrap_or(0)
}

fn main() {
    let mut files: Vec<PathBuf> = match std::fs::read_dir(logs_dir()) {
        Ok(d) => d
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "log"))
            .collect(),
        Err(e) => {
            eprintln!(
                "no logs at {}: {e}; nothing to measure",
                logs_dir().display()
            );
            return;
        }
    };
    files.sort();
    let mut frame = Frame::default();
    for (label, with_world) in [("frames only", false), ("frames + world state", true)] {
        let rss_before = peak_rss_kib();
        let mut rss_after_first = 0;
        let mut total_bytes = 0u64;
        let mut frames = 0u64;
        let start = Instant::now();
        let rounds = 40;
        for round in 0..rounds {
            for f in &files {
                let mut reader = LogReader::open(f).expect("real log opens");
                let mut world = WorldState::new();
                while reader.read_frame(&mut frame).expect("real log reads") {
                    frames += 1;
                    if with_world {
                        world.apply(&frame);
                    }
                }
                total_bytes += reader.position();
            }
            if round == 0 {
                rss_after_first = peak_rss_kib();
            }
        }
        let secs = start.elapsed().as_secs_f64();
        println!(
            "{label:>22}: {:.1} MB in {secs:.3} s = {:.0} MB/s ({frames} frames); \
             peak RSS {} KiB before, {} KiB after 1 round, {} KiB after {rounds} rounds",
            total_bytes as f64 / 1e6,
            total_bytes as f64 / 1e6 / secs,
            rss_before,
            rss_after_first,
            peak_rss_kib()
        );
    }
}
