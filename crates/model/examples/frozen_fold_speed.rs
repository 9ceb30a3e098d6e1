//! How much the BN fold saves on a frozen backbone at training batch size (the reason
//! `run::freeze_backbone` folds the frozen stages): the whole Lite0 network at batch 32 on
//! 2 libtorch threads, eval-mode training graph vs folded NCHW vs folded channels-last.
//! `cargo run --release -p priboot-model --example frozen_fold_speed` (torch env).
use priboot_model::{BackboneKind, Layout, Model, ModelConfig};
use std::time::Instant;
use tch::{Device, Kind, Tensor};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    priboot_model::set_threads(2);
    let cfg = ModelConfig::with_backbone(BackboneKind::EfficientnetLite0);
    let m = Model::new(&cfg, Device::Cpu)?;
    let x = Tensor::randn([32, 3, 224, 224], (Kind::Float, Device::Cpu));
    let vm = Tensor::randn([32, 11], (Kind::Float, Device::Cpu));
    let nchw = m.net.fold_backbone(Layout::Contiguous);
    let cl = m.net.fold_backbone(Layout::ChannelsLast);
    for round in 0..3 {
        let t = Instant::now();
        tch::no_grad(|| m.net.forward_t(&x, &vm, false))?;
        let a = t.elapsed().as_secs_f64();
        let t = Instant::now();
        tch::no_grad(|| m.net.forward_folded(&nchw, &x, &vm))?;
        let b = t.elapsed().as_secs_f64();
        let t = Instant::now();
        tch::no_grad(|| m.net.forward_folded(&cl, &x, &vm))?;
        let c = t.elapsed().as_secs_f64();
        println!("round {round}: eval graph {a:.3}s folded {b:.3}s folded+cl {c:.3}s (batch 32)");
    }
    Ok(())
}
