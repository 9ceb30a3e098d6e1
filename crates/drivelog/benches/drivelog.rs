//! `cargo bench -p priboot-drivelog`: driving-log write and read speed on synthetic 100-actor
//! traffic beside the Python reader (msgpack + zstandard) on the same file, the size beside
//! per-frame gzip-compressed JSON (the usual per-frame annotation layout), and the import speed
//! of the four real CARLA recordings.

use priboot_drivelog::import::{CarlaImport, ImportOptions};
use priboot_drivelog::{synth, DriveLogReader, DriveLogWriter};
use std::process::Command;
use std::time::Instant;

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data");

fn best_of<T>(n: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..n {
        let t = Instant::now();
        let v = f();
        best = best.min(t.elapsed().as_secs_f64());
        out = Some(v);
    }
    (best, out.expect("n > 0"))
}

fn main() {
    let frames_n = 1200u64;
    let actors = 100;
    let h = synth::header(2000);
    let frames: Vec<_> = (0..frames_n).map(|k| synth::frame(&h, k, actors)).collect();
    let (tw, bytes) = best_of(5, || {
        let mut w = DriveLogWriter::new(Vec::new(), &h, "mem").unwrap();
        for f in &frames {
            w.write(f).unwrap();
        }
        w.finish().unwrap()
    });
    let (tr, n) = best_of(5, || {
        let mut r = DriveLogReader::new(&bytes[..], "mem", None).unwrap();
        let mut n = 0u64;
        while let Some(f) = r.next_frame().unwrap() {
            n += f.snapshot.actors.len() as u64 / actors as u64;
        }
        n
    });
    assert_eq!(n, frames_n);
    let mb = bytes.len() as f64 / 1e6;
    println!(
        "synthetic: {frames_n} frames x {actors} actors, {} bytes ({:.0} B/frame)",
        bytes.len(),
        bytes.len() as f64 / frames_n as f64
    );
    println!(
        "priboot write: {:>9.0} frames/s  ({:.3} s)",
        frames_n as f64 / tw,
        tw
    );
    println!(
        "priboot read:  {:>9.0} frames/s  ({:.3} s, {:.1} MB/s of file)",
        frames_n as f64 / tr,
        tr,
        mb / tr
    );

    let dir = std::env::temp_dir().join(format!("priboot-drivelog-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("synthetic.pdl");
    std::fs::write(&path, &bytes).unwrap();
    let setup = Command::new("bash")
        .arg(format!("{ROOT}/scripts/setup_drivelog_venv.sh"))
        .output();
    match setup {
        Ok(o) if o.status.success() => {
            let py = String::from_utf8_lossy(&o.stdout).trim().to_string();
            let out = Command::new(py)
                .arg(format!("{ROOT}/scripts/drivelog_bench_reference.py"))
                .arg(&path)
                .output()
                .expect("python runs");
            print!("{}", String::from_utf8_lossy(&out.stdout));
            eprint!("{}", String::from_utf8_lossy(&out.stderr));
        }
        _ => {
            println!("python reference: venv not available (scripts/setup_drivelog_venv.sh failed)")
        }
    }
    std::fs::remove_dir_all(&dir).ok();

    let map = priboot_map::Map::from_file(format!("{DATA}/maps/Town01.xodr")).expect("Town01");
    let logs = [
        "DistanceToLaneCenter_0.9.10.log",
        "DistanceBetweenVehicles_0.9.10.log",
        "DistanceToLaneCenter_0.9.13.log",
        "DistanceBetweenVehicles_0.9.13.log",
    ];
    let (ti, (rec, out)) = best_of(3, || {
        let (mut rec, mut out) = (0u64, 0u64);
        for l in logs {
            let imp = CarlaImport::prepare(
                format!("{DATA}/carla_logs/{l}"),
                &map,
                ImportOptions::default(),
            )
            .unwrap();
            let mut w = DriveLogWriter::new(Vec::new(), imp.header(), "mem").unwrap();
            let r = imp.run(|f| w.write(&f)).unwrap();
            w.finish().unwrap();
            rec += r.recorder_frames;
            out += r.frames;
        }
        (rec, out)
    });
    println!(
        "import of the 4 real recordings (6.15 MB, {rec} recorder frames -> {out} frames at 20 Hz, two passes, written to memory): {:.3} s = {:.0} recorder frames/s",
        ti,
        rec as f64 / ti
    );
}
