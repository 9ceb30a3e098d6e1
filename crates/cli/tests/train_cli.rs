//! `priboot train`: without the `torch` feature a one-line build hint and exit 2; with it,
//! one epoch on two tiny synthetic logs; a second run without `--resume` is refused, and a
//! resume with other data settings too (exact resume itself: priboot-model's tests).
use std::process::Command;

fn priboot(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_priboot"))
        .args(args)
        .output()
        .expect("run priboot")
}

#[cfg(not(feature = "torch"))]
#[test]
fn without_torch_train_explains_how_to_build() {
    let out = priboot(&["train", "--data", "nowhere", "-o", "nowhere"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--features torch"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
}

#[cfg(feature = "torch")]
#[test]
fn trains_one_epoch_and_guards_the_run() {
    use priboot_drivelog::{synth, DriveLogWriter};
    let dir = std::env::temp_dir().join(format!("priboot-train-cli-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let logs = dir.join("logs");
    std::fs::create_dir_all(&logs).unwrap();
    // Two straight synthetic routes of 48 frames (2.4 s): a few samples each with the 2 s
    // of future the targets need.
    for id in ["0", "1"] {
        let mut h = synth::header(200);
        h.route_id = id.into();
        let mut w = DriveLogWriter::create(logs.join(format!("route_{id}.pdl")), &h).unwrap();
        for k in 0..48 {
            w.write(&synth::frame(&h, k, 4)).unwrap();
        }
        w.finish().unwrap();
    }
    let cfg = dir.join("train.json");
    std::fs::write(
        &cfg,
        r#"{"model": {"backbone": "efficientnet_lite0"}, "batch_size": 4, "epochs": 1, "lr": 1e-3}"#,
    )
    .unwrap();
    let maps = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/maps");
    let run = dir.join("run");
    let args = |extra: &[&str]| {
        let mut v = vec![
            "train",
            "--data",
            logs.to_str().unwrap(),
            "--maps",
            maps,
            "--config",
            cfg.to_str().unwrap(),
            "-o",
            run.to_str().unwrap(),
            "--val-routes",
            "1",
            "--quiet",
        ];
        v.extend_from_slice(extra);
        v.iter().map(|s| s.to_string()).collect::<Vec<_>>()
    };
    let go = |extra: &[&str]| {
        let a = args(extra);
        let r: Vec<&str> = a.iter().map(String::as_str).collect();
        priboot(&r)
    };
    let out = go(&[]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("1 epochs"), "{stdout}");
    // Again without --resume: refused, the run is kept.
    let out = go(&[]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--resume"));
    let csv = std::fs::read_to_string(run.join("curves.csv")).unwrap();
    assert_eq!(csv.lines().count(), 2, "{csv}");
    for f in [
        "train_config.json",
        "data_config.json",
        "curves.png",
        "last/model.safetensors",
        "last/optimizer.safetensors",
        "last/state.json",
        "best/config.json",
    ] {
        assert!(run.join(f).is_file(), "{f}");
    }
    let saved = std::fs::read_to_string(run.join("data_config.json")).unwrap();
    assert!(saved.contains("\"augment\": true"), "{saved}");
    // The data side is checked on resume too.
    let out = go(&["--resume", "--epochs", "3", "--no-augment"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("data differs"));
    let _ = std::fs::remove_dir_all(&dir);
}
