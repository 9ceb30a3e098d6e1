//! `priboot dataset info` and `show` on a small synthetic log (drivelog's synthetic
//! frames: a straight route on Town01's ground).
use priboot_drivelog::{synth, DriveLogWriter};
use std::process::Command;

const MAPS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/maps");

#[test]
fn dataset_info_and_show() {
    let dir = std::env::temp_dir().join(format!("priboot-dataset-cli-{}", std::process::id()));
    let logs = dir.join("logs");
    std::fs::create_dir_all(&logs).unwrap();
    let h = synth::header(400);
    let mut w = DriveLogWriter::create(logs.join("route_0.pdl"), &h).unwrap();
    for k in 0..100 {
        w.write(&synth::frame(&h, k, 4)).unwrap();
    }
    w.finish().unwrap();

    let out = Command::new(env!("CARGO_BIN_EXE_priboot"))
        .args(["dataset", "info", "--per-route"])
        .arg(&logs)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("Routes: 1 (Town01 ×1)"), "{text}");
    assert!(text.contains("Samples: 60"), "{text}");
    assert!(
        text.contains("LANEFOLLOW") && text.contains("collision 1"),
        "{text}"
    );

    let png = dir.join("s.png");
    let out = Command::new(env!("CARGO_BIN_EXE_priboot"))
        .args([
            "dataset",
            "show",
            "--sample",
            "5",
            "--lateral",
            "1",
            "--maps",
            MAPS,
            "-o",
        ])
        .arg(&png)
        .arg(&logs)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        text.contains("augmented: shift +0.00 m forward, +1.00 m right"),
        "{text}"
    );
    // Two full BEVs side by side: 800 + 8 + 800 columns.
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&png).unwrap()));
    let info = decoder.read_info().unwrap();
    assert_eq!((info.info().width, info.info().height), (1608, 1000));

    // --augment draws the shift the loader would give (seed 0, epoch 2).
    let out = Command::new(env!("CARGO_BIN_EXE_priboot"))
        .args([
            "dataset",
            "show",
            "--sample",
            "7",
            "--augment",
            "--epoch",
            "2",
            "--maps",
            MAPS,
            "-o",
        ])
        .arg(&png)
        .arg(&logs)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && text.contains("augmented: shift"),
        "{text}"
    );

    let out = Command::new(env!("CARGO_BIN_EXE_priboot"))
        .args(["dataset", "show", "--sample", "60", "--maps", MAPS, "-o"])
        .arg(&png)
        .arg(&logs)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--sample 60") && err.contains("60 samples"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
