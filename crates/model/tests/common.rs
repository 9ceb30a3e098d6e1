//! Helpers shared by the model crate's integration tests.
#![allow(dead_code)]
use std::path::PathBuf;
use std::process::Command;

/// The venv's python (`scripts/setup_torch.sh --env` exports it). None → the test is
/// skipped, unless PRIBOOT_REQUIRE_TORCH_TESTS=1 (the torch CI sets it), which fails it.
pub fn torch_python() -> Option<PathBuf> {
    match std::env::var_os("PRIBOOT_TORCH_PYTHON") {
        Some(p) => Some(PathBuf::from(p)),
        None => {
            assert!(
                std::env::var("PRIBOOT_REQUIRE_TORCH_TESTS").as_deref() != Ok("1"),
                "PRIBOOT_TORCH_PYTHON is unset but PRIBOOT_REQUIRE_TORCH_TESTS=1"
            );
            eprintln!(
                "skipped: PRIBOOT_TORCH_PYTHON unset (source <(scripts/setup_torch.sh --env))"
            );
            None
        }
    }
}

pub fn script() -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scripts/model_reference.py"
    ))
}

/// Runs the reference script with `args`; returns its stdout.
pub fn run_reference(python: &PathBuf, args: &[&str]) -> String {
    let out = Command::new(python)
        .arg(script())
        .args(args)
        .env("PRIBOOT_TORCH_THREADS", "2")
        .output()
        .expect("run the reference script");
    assert!(
        out.status.success(),
        "reference script failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("utf-8 output")
}

pub fn scratch_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("priboot-model-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

pub fn max_abs_diff(a: &tch::Tensor, b: &tch::Tensor) -> f64 {
    assert_eq!(a.size(), b.size());
    (a - b).abs().max().double_value(&[])
}

/// The weights of the checkpoint in `dir`, by name.
pub fn load_weights(dir: &std::path::Path) -> Vec<(String, tch::Tensor)> {
    let model = priboot_model::Model::load(dir, tch::Device::Cpu).unwrap();
    priboot_model::run::named_weights(&model)
}

/// A run's state with its wall-clock fields zeroed (the rest must be deterministic).
pub fn without_timing(s: &priboot_model::run::RunState) -> priboot_model::run::RunState {
    let mut s = s.clone();
    for r in &mut s.history {
        r.train_seconds = 0.0;
        r.samples_per_s = 0.0;
        r.val_seconds = 0.0;
    }
    s
}
