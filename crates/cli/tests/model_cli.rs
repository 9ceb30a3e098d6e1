//! `priboot model`: without the `torch` feature a one-line build hint and exit 2; with it,
//! init → info → predict (--draw) on a tiny from-scratch checkpoint.
use std::process::Command;

fn priboot(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_priboot"))
        .args(args)
        .output()
        .expect("run priboot")
}

#[cfg(feature = "torch")]
fn temp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("priboot-model-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[cfg(not(feature = "torch"))]
#[test]
fn without_torch_model_commands_explain_how_to_build() {
    let out = priboot(&["model", "info", "nowhere"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--features torch"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
}

#[cfg(feature = "torch")]
#[test]
fn init_info_predict_draw() {
    let dir = temp("flow");
    let ckpt = dir.join("ckpt");
    // Small sizes keep the debug-build test quick; the config travels in the checkpoint.
    let cfg = dir.join("cfg.json");
    std::fs::write(
        &cfg,
        r#"{"crop_size": 64, "resize_size": 72, "num_waypoints": 3}"#,
    )
    .unwrap();
    let c = cfg.to_str().unwrap();
    let k = ckpt.to_str().unwrap();
    let out = priboot(&[
        "model",
        "init",
        "--backbone",
        "b0",
        "--from-scratch",
        "--config",
        c,
        "-o",
        k,
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );

    let out = priboot(&["model", "info", k]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success());
    assert!(
        text.contains("efficientnet_b0") && text.contains("5791815"),
        "{text}"
    );

    // A 100×80 black BEV (the 1000×800 render, scaled down).
    let bev = dir.join("bev.png");
    {
        let f = std::fs::File::create(&bev).unwrap();
        let mut enc = png::Encoder::new(std::io::BufWriter::new(f), 80, 100);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.write_header()
            .unwrap()
            .write_image_data(&vec![0u8; 80 * 100 * 3])
            .unwrap();
    }
    let drawn = dir.join("drawn.png");
    let args = [
        "model",
        "predict",
        k,
        "--bev",
        bev.to_str().unwrap(),
        "--target",
        "20,-3",
        "--command",
        "left",
        "--draw",
        drawn.to_str().unwrap(),
    ];
    let out = priboot(&args);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        text.lines()
            .filter(|l| l.trim_start().starts_with(char::is_numeric))
            .count(),
        3,
        "{text}"
    );
    assert!(drawn.is_file());

    // Bad input: the wrong number of raw measurements is exit 2 with a reason.
    let out = priboot(&[
        "model",
        "predict",
        k,
        "--bev",
        bev.to_str().unwrap(),
        "--vm",
        "1,2,3",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("expects 11"));
    let _ = std::fs::remove_dir_all(&dir);
}
