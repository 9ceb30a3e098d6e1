//! Benchmark of the generated town: build (generate the OpenDRIVE text), write, and load it back
//! with priboot-map, with wall times and the process's peak resident memory.
//!
//! `cargo run --release -p priboot-towngen --example town_bench -- --size 10km --seed 1`
use priboot_towngen::{generate_town_with_summary, parse_size, TownSpec};
use std::time::Instant;

/// Peak resident set size of this process so far (Linux `VmHWM`), MB.
fn peak_rss_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

/// CPU time (user + system) of this process so far, seconds: on a shared machine the wall time
/// includes waiting for a core, this does not.
fn cpu_s() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let rest = stat.rsplit_once(')').map_or("", |(_, r)| r);
    let f: Vec<f64> = rest
        .split_whitespace()
        .filter_map(|x| x.parse().ok())
        .collect();
    // rest starts at field 3 (state, not numeric, filtered out) so utime is f[10], stime f[11].
    f.get(10)
        .zip(f.get(11))
        .map_or(f64::NAN, |(u, s)| (u + s) / 100.0)
}

fn fmt_rss() -> String {
    peak_rss_mb().map_or("n/a".into(), |m| format!("{m:.0} MB"))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut size = "10km".to_string();
    let mut seed = 1u64;
    let mut out = std::env::temp_dir().join("priboot_town_bench.xodr");
    let mut i = 0;
    while i < args.len() {
        let value = args
            .get(i + 1)
            .ok_or_else(|| format!("{} needs a value", args[i]))?;
        match args[i].as_str() {
            "--size" => size = value.clone(),
            "--seed" => seed = value.parse()?,
            "-o" | "--output" => out = value.into(),
            other => return Err(format!("unknown argument {other}").into()),
        }
        i += 2;
    }
    let spec = TownSpec::new(parse_size(&size)?, seed);

    let (t0, c0) = (Instant::now(), cpu_s());
    let (text, sum) = generate_town_with_summary(&spec)?;
    let build_s = t0.elapsed().as_secs_f64();
    let build_cpu = cpu_s() - c0;
    let rss_build = fmt_rss();
    std::fs::write(&out, &text)?;
    drop(text);
    println!(
        "town {size} seed {seed}: {} roads, {} junctions, {:.0} km driving lanes, {:.1} MB xodr",
        sum.roads,
        sum.junctions,
        sum.driving_lane_km,
        sum.bytes as f64 / 1e6
    );
    println!(
        "build (generate xodr text): {build_s:.3} s wall, {build_cpu:.2} s CPU, peak RSS so far {rss_build}"
    );

    let (t1, c1) = (Instant::now(), cpu_s());
    let map = priboot_map::Map::from_file(&out)?;
    let load_s = t1.elapsed().as_secs_f64();
    let load_cpu = cpu_s() - c1;
    println!(
        "load (priboot-map Map::from_file): {load_s:.3} s wall, {load_cpu:.2} s CPU, {} lanes; peak RSS of the process {}",
        map.lanes().len(),
        fmt_rss()
    );
    Ok(())
}
