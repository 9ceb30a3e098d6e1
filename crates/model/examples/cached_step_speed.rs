//! What caching the frozen prefix (`priboot_model::cache`) saves per training step: Lite0 at
//! batch 32 on 2 libtorch threads with the first stages frozen and folded (channels-last,
//! as `run::freeze_backbone` runs them), rounds that alternate
//! - an uncached step: the whole network forward + backward, clip, Adam;
//! - a cached step: the layers after the prefix on its activations, forward + backward,
//!   clip, Adam (what an epoch over `cached_prefix_samples` costs per batch);
//! - the prefix forward alone (what filling the cache costs per batch, BEV drawing aside),
//!
//! so that all three see the same machine load; prints each round and the medians.
//! `cargo run --release -p priboot-model --example cached_step_speed -- [FREEZE] [ROUNDS]`
//! (torch env; defaults 7 and 9).
use priboot_model::adam::{Adam, AdamConfig};
use priboot_model::run::freeze_backbone;
use priboot_model::{BackboneKind, Model, ModelConfig, Prediction};
use std::time::Instant;
use tch::{Device, Kind, Tensor};

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    priboot_model::set_threads(2);
    let mut args = std::env::args().skip(1);
    let freeze: i64 = args.next().map(|a| a.parse()).transpose()?.unwrap_or(7);
    let rounds: usize = args.next().map(|a| a.parse()).transpose()?.unwrap_or(9);
    let cfg = ModelConfig {
        freeze_backbone_stages: freeze,
        ..ModelConfig::with_backbone(BackboneKind::EfficientnetLite0)
    };
    let mut m = Model::new(&cfg, Device::Cpu)?;
    freeze_backbone(&mut m);
    let mut adam = Adam::new(&m.vs, AdamConfig::default());
    let x = Tensor::randn([32, 3, 224, 224], (Kind::Float, Device::Cpu));
    let vm = Tensor::randn([32, 11], (Kind::Float, Device::Cpu));
    let acts = m
        .net
        .prefix_activations(&x, &vm)?
        .ok_or("no frozen prefix: FREEZE must be >= 1")?;
    let loss =
        |p: &Prediction| p.waypoints.abs().mean(Kind::Float) + p.speed.abs().mean(Kind::Float);
    let mut step = |pred: Prediction| {
        adam.zero_grad();
        loss(&pred).backward();
        let _ = adam.clip_grad_norm(100.0);
        adam.step();
    };
    println!(
        "Lite0, freeze_backbone_stages {freeze}, batch 32, 2 threads, activations {:?}",
        acts.size()
    );
    let (mut whole, mut cached, mut prefix) = (Vec::new(), Vec::new(), Vec::new());
    for round in 0..rounds {
        let t = Instant::now();
        step(m.net.forward_t(&x, &vm, true)?);
        whole.push(t.elapsed().as_secs_f64());
        let t = Instant::now();
        step(m.net.forward_after_prefix(&acts, &vm, true)?);
        cached.push(t.elapsed().as_secs_f64());
        let t = Instant::now();
        let _ = m.net.prefix_activations(&x, &vm)?;
        prefix.push(t.elapsed().as_secs_f64());
        println!(
            "round {round}: uncached step {:.3}s  cached step {:.3}s  prefix forward {:.3}s",
            whole[round], cached[round], prefix[round]
        );
    }
    let (w, c, p) = (median(&mut whole), median(&mut cached), median(&mut prefix));
    println!(
        "median: uncached step {w:.3}s ({:.1} samples/s)  cached step {c:.3}s ({:.1} samples/s)  prefix forward {p:.3}s ({:.1} samples/s)",
        32.0 / w,
        32.0 / c,
        32.0 / p
    );
    Ok(())
}
