//! Parity with PyTorch: the same network built in Python (torchvision B0 / lite package
//! Lite0, fixed seed) loads here and gives the same waypoints in eval mode, and one AdamW
//! training step on the same batch gives the same weights and outputs.
mod common;

use common::{max_abs_diff, run_reference, scratch_dir, torch_python};
use priboot_model::{Batch, Model, TrainConfig, Trainer};
use std::collections::HashMap;
use tch::{Device, Tensor};

fn parity(backbone: &str) {
    let Some(py) = torch_python() else { return };
    priboot_model::set_threads(2);
    let dir = scratch_dir(&format!("parity-{backbone}"));
    run_reference(
        &py,
        &[
            "parity",
            dir.to_str().unwrap(),
            "--backbone",
            backbone,
            "--batch",
            "2",
        ],
    );
    let io: HashMap<String, Tensor> = Tensor::read_safetensors(dir.join("io.safetensors"))
        .unwrap()
        .into_iter()
        .collect();
    let model = Model::load(&dir, Device::Cpu).expect("load the Python weights");

    // The backbone's own torch.save .pth loads by its native key names too.
    let mut fresh = Model::new(model.config(), Device::Cpu).unwrap();
    let report = fresh
        .load_backbone(&dir.join("backbone.pth"))
        .expect("load backbone.pth");
    let (ours, theirs) = (model.vs.variables(), fresh.vs.variables());
    let mut compared = 0;
    for (name, v) in ours
        .iter()
        .filter(|(k, _)| k.starts_with(priboot_model::model::BACKBONE_PREFIX))
    {
        assert_eq!(
            max_abs_diff(v, &theirs[name]),
            0.0,
            "{name} differs after load_backbone"
        );
        compared += 1;
    }
    assert_eq!(compared, report.loaded);

    let pred = model.predict(&io["image"], &io["vm"]).unwrap();
    let d_wp = max_abs_diff(&pred.waypoints, &io["eval_wp"]);
    let d_sp = max_abs_diff(&pred.speed, &io["eval_speed"]);
    let scale = io["eval_wp"].abs().max().double_value(&[]);
    eprintln!("[{backbone}] eval: max|Δwaypoint| {d_wp:.3e} (|wp| up to {scale:.3}), max|Δspeed| {d_sp:.3e}");
    assert!(
        d_wp < 1e-4 && d_sp < 1e-4,
        "eval mode differs: {d_wp} {d_sp}"
    );

    let lr = io["lr"].double_value(&[0]);
    let mut trainer = Trainer::new(
        &model,
        TrainConfig {
            lr,
            weight_decay: 0.01,
            speed_weight: 0.05,
        },
    )
    .unwrap();
    let batch = Batch {
        image: io["image"].shallow_clone(),
        vm: io["vm"].shallow_clone(),
        waypoints: io["target_wp"].shallow_clone(),
        speed: io["target_speed"].shallow_clone(),
    };
    let loss = trainer.step(&model, &batch).unwrap();
    let py_loss = io["loss"].double_value(&[0]);
    eprintln!("[{backbone}] train step: loss {loss:.7} (PyTorch {py_loss:.7})");
    assert!(
        (loss - py_loss).abs() < 1e-5,
        "training loss differs: {loss} vs {py_loss}"
    );

    let after: HashMap<String, Tensor> =
        Tensor::read_safetensors(dir.join("after_step.safetensors"))
            .unwrap()
            .into_iter()
            .collect();
    let vars = model.vs.variables();
    let mut worst = (0.0f64, String::new());
    for (name, v) in &vars {
        let d = max_abs_diff(v, &after[name]);
        if d > worst.0 {
            worst = (d, name.clone());
        }
    }
    eprintln!(
        "[{backbone}] after step: max|Δweight| {:.3e} at {} ({} tensors)",
        worst.0,
        worst.1,
        vars.len()
    );
    assert!(worst.0 < 1e-4, "weights after the step differ: {worst:?}");
    // The step must actually have moved the weights (else the check above proves nothing).
    let before: HashMap<String, Tensor> = Tensor::read_safetensors(dir.join("model.safetensors"))
        .unwrap()
        .into_iter()
        .collect();
    let moved = max_abs_diff(&vars["output_traj.weight"], &before["output_traj.weight"]);
    assert!(
        moved > lr / 2.0,
        "the optimiser step did not change the weights ({moved})"
    );

    let pred = model.predict(&io["image"], &io["vm"]).unwrap();
    let d_after = max_abs_diff(&pred.waypoints, &io["after_wp"]);
    eprintln!("[{backbone}] eval after step: max|Δwaypoint| {d_after:.3e}");
    assert!(d_after < 1e-4, "outputs after the step differ: {d_after}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn parity_efficientnet_b0() {
    parity("b0");
}

#[test]
fn parity_efficientnet_lite0() {
    parity("lite0");
}
