//! Training speed on synthetic data: `cargo run --release -p priboot-model --example
//! train_synthetic -- [lite0|b0] [crop] [batch] [batches] [epochs]`. Prints samples/s per
//! epoch (the first epoch includes libtorch's warm-up).
use priboot_model::batch::synthetic_batches;
use priboot_model::{train_run, BackboneKind, ModelConfig, RunOptions, TrainRunConfig, VecSource};

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let arg = |i: usize, d: &str| a.get(i).cloned().unwrap_or_else(|| d.to_string());
    let backbone: BackboneKind = arg(0, "lite0").parse().expect("backbone");
    let crop: i64 = arg(1, "224").parse().expect("crop");
    let batch: usize = arg(2, "32").parse().expect("batch");
    let batches: usize = arg(3, "4").parse().expect("batches");
    let epochs: u64 = arg(4, "2").parse().expect("epochs");
    let threads: i32 = std::env::var("PRIBOOT_TORCH_THREADS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(2);
    priboot_model::set_threads(threads);
    let cfg = TrainRunConfig {
        model: ModelConfig {
            backbone,
            crop_size: crop,
            resize_size: crop,
            ..ModelConfig::default()
        },
        epochs,
        batch_size: batch,
        patience: 0,
        ..TrainRunConfig::default()
    };
    let size = crop as usize;
    let train = VecSource::new(synthetic_batches(&cfg.model, batches, batch, size, 1));
    let val = VecSource::new(synthetic_batches(&cfg.model, 1, batch, size, 2));
    let out = std::env::temp_dir().join(format!("priboot-train-synthetic-{}", std::process::id()));
    let s = train_run(
        &cfg,
        train,
        val,
        &out,
        &RunOptions {
            progress: true,
            ..RunOptions::default()
        },
    )
    .expect("train");
    println!(
        "{} crop {crop} batch {batch}, {threads} threads: samples/s per epoch {:?}",
        backbone.name(),
        s.state
            .history
            .iter()
            .map(|r| (r.samples_per_s * 10.0).round() / 10.0)
            .collect::<Vec<_>>()
    );
    let _ = std::fs::remove_dir_all(&out);
}
