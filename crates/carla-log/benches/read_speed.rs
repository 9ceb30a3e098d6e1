//! Reading speed of the recorder reader: `cargo bench -p priboot-carla-log`.
//!
//! 1. The four real logs, read from disk (page cache) in rounds with one reused frame, without
//!    and with the world-state accumulator: best and median round in MB/s.
//!    Beside it, `scripts/carla_log_reference_read.py` (plain Python, `struct`) on the same files.
//! 2. Memory: one real log's frames streamed 200 times over (a ~670 MB recording that never
//!    exists on disk) through `LogReader::new`; peak RSS before and after shows that memory does
//!    not grow with file length.

use priboot_carla_log::{Frame, LogReader, WorldState};
use std::io::{BufReader, Read};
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

/// The header once, then the frame bytes `repeats` times.
struct Repeat<'a> {
    header: &'a [u8],
    body: &'a [u8],
    repeats: usize,
    done: usize,
    pos: usize,
}

impl Read for Repeat<'_> {
    fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
        if self.pos < self.header.len() {
            let n = out.len().min(self.header.len() - self.pos);
            out[..n].copy_from_slice(&self.header[self.pos..self.pos + n]);
            self.pos += n;
            return Ok(n);
        }
        if self.done == self.repeats {
            return Ok(0);
        }
        let at = self.pos - self.header.len();
        let n = out.len().min(self.body.len() - at);
        out[..n].copy_from_slice(&self.body[at..at + n]);
        self.pos += n;
        if at + n == self.body.len() {
            self.done += 1;
            self.pos = self.header.len();
        }
        Ok(n)
    }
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
    println!(
        "machine: {} CPUs visible",
        std::thread::available_parallelism().map_or(0, |n| n.get())
    );
    for (label, with_world) in [("frames only", false), ("frames + world state", true)] {
        let mut rounds_mbps = Vec::new();
        let mut bytes_per_round = 0u64;
        for _ in 0..25 {
            let start = Instant::now();
            bytes_per_round = 0;
            for f in &files {
                let mut reader = LogReader::open(f).expect("real log opens");
                let mut world = WorldState::new();
                while reader.read_frame(&mut frame).expect("real log reads") {
                    if with_world {
                        world.apply(&frame);
                    }
                }
                bytes_per_round += reader.position();
            }
            rounds_mbps.push(bytes_per_round as f64 / 1e6 / start.elapsed().as_secs_f64());
        }
        rounds_mbps.sort_by(f64::total_cmp);
        println!(
            "{label:>22}: 4 real logs, {:.2} MB per round, 25 rounds: best {:.0} MB/s, median {:.0} MB/s, worst {:.0} MB/s",
            bytes_per_round as f64 / 1e6,
            rounds_mbps[rounds_mbps.len() - 1],
            rounds_mbps[rounds_mbps.len() / 2],
            rounds_mbps[0]
        );
    }

    // Reference: plain Python decoding the same records (skipped when python3 is missing).
    let script = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scripts/carla_log_reference_read.py"
    );
    match std::process::Command::new("python3")
        .arg(script)
        .args(&files)
        .output()
    {
        Ok(out) if out.status.success() => {
            print!(
                "{:>22}: {}",
                "reference",
                String::from_utf8_lossy(&out.stdout)
            )
        }
        Ok(out) => eprintln!("reference failed: {}", String::from_utf8_lossy(&out.stderr)),
        Err(e) => eprintln!("reference not run (python3: {e})"),
    }

    // Memory: stream the biggest log's frames many times over.
    let big = files
        .iter()
        .max_by_key(|f| std::fs::metadata(f).map_or(0, |m| m.len()))
        .unwrap();
    let bytes = std::fs::read(big).unwrap();
    let header_len = LogReader::new(bytes.as_slice()).unwrap().header().byte_len as usize;
    let (header, body) = bytes.split_at(header_len);
    let repeats = 200;
    let rss_before = peak_rss_kib();
    let src = Repeat {
        header,
        body,
        repeats,
        done: 0,
        pos: 0,
    };
    let mut reader = LogReader::new(BufReader::with_capacity(1 << 16, src)).unwrap();
    let mut world = WorldState::new();
    let start = Instant::now();
    let mut frames = 0u64;
    while reader.read_frame(&mut frame).expect("repeated log reads") {
        world.apply(&frame);
        frames += 1;
    }
    let secs = start.elapsed().as_secs_f64();
    println!(
        "{:>22}: {} x {} = {:.0} MB streamed, {frames} frames, {:.0} MB/s; peak RSS {} KiB before, {} KiB after",
        "long stream + world",
        big.file_name().unwrap().to_string_lossy(),
        repeats,
        reader.position() as f64 / 1e6,
        reader.position() as f64 / 1e6 / secs,
        rss_before,
        peak_rss_kib()
    );
}
