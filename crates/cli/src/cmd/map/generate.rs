//! `priboot map generate`: write a procedurally generated OpenDRIVE town (the embedded default).
use anyhow::Context;
use clap::Args;
use priboot_towngen::{generate_town_with_summary, parse_size, TownSpec};
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args)]
pub struct GenerateArgs {
    /// Side of the square town: "500m", "2km", "10km" (CARLA's Town12 is about 10 km).
    #[arg(long, default_value = "2km")]
    pub size: String,
    /// Seed of every random choice; same size and seed give a byte-identical file.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output OpenDRIVE file (.xodr).
    #[arg(short, long)]
    pub output: PathBuf,
}

pub fn run(a: GenerateArgs) -> anyhow::Result<()> {
    let size_m = parse_size(&a.size).context("--size")?;
    let spec = TownSpec::new(size_m, a.seed);
    let t0 = Instant::now();
    let (text, sum) = generate_town_with_summary(&spec).context("generating the town")?;
    let built_s = t0.elapsed().as_secs_f64();
    std::fs::write(&a.output, &text).with_context(|| format!("writing {}", a.output.display()))?;
    println!(
        "wrote {} ({:.1} MB) in {:.2} s: {:.0} m x {:.0} m town, seed {}",
        a.output.display(),
        sum.bytes as f64 / 1e6,
        built_s,
        sum.size_m,
        sum.size_m,
        a.seed
    );
    println!(
        "  roads {} ({} streets, {} connecting, {} walkways), junctions {} ({} signalised, {} stop-sign)",
        sum.roads,
        sum.streets,
        sum.connecting_roads,
        sum.walkway_roads,
        sum.junctions,
        sum.signalised_junctions,
        sum.stop_junctions
    );
    println!("  driving lanes {:.1} km", sum.driving_lane_km);
    println!(
        "  signals: {} traffic lights, {} stop signs, {} speed-limit signs; {} crosswalks",
        sum.traffic_lights, sum.stop_signs, sum.speed_signs, sum.crosswalks
    );
    Ok(())
}
