//! `priboot demo`, small: the whole chain on a tiny generated town, scores reproducible.

use std::process::Command;

#[test]
fn tiny_demo_writes_a_report_whose_results_rescore_identically() {
    let dir = std::env::temp_dir().join(format!("priboot-demo-{}", std::process::id()));
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_priboot"));
    cmd.args([
        "demo",
        "--size",
        "600m",
        "--routes",
        "1",
        "--route-length",
        "300m",
    ])
    .args(["--no-gif", "--jobs", "1"]);
    if cfg!(feature = "torch") {
        // The torch build's PRIBOOT part, without the minutes of CPU training: an untrained
        // checkpoint drives a few seconds (training itself is tested in the model crate).
        let ckpt = std::env::temp_dir().join(format!("priboot-demo-ckpt-{}", std::process::id()));
        let init = Command::new(env!("CARGO_BIN_EXE_priboot"))
            .args([
                "model",
                "init",
                "--backbone",
                "lite0",
                "--from-scratch",
                "-o",
            ])
            .arg(&ckpt)
            .output()
            .expect("run priboot model init");
        assert!(
            init.status.success(),
            "{}",
            String::from_utf8_lossy(&init.stderr)
        );
        cmd.arg("--checkpoint")
            .arg(&ckpt)
            .args(["--priboot-max-s", "3"]);
    }
    let out = cmd.arg("-o").arg(&dir).output().expect("run priboot demo");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in [
        "town.xodr",
        "town.png",
        "routes.xml",
        "results_autopilot.json",
        "report.md",
    ] {
        assert!(dir.join(f).exists(), "{f} missing");
    }
    assert!(dir.join("replay/RouteScenario_0_rep0.png").exists());
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(
        report.contains("## Scores") && report.contains("| autopilot |"),
        "{report}"
    );

    // The results JSON is the Leaderboard's layout: `priboot score` reproduces its global record.
    let results = dir.join("results_autopilot.json");
    let text = std::fs::read_to_string(&results).unwrap();
    let file: serde_json::Value = serde_json::from_str(&text).unwrap();
    let recorded = &file["_checkpoint"]["global_record"]["scores_mean"]["score_composed"];
    let scored = Command::new(env!("CARGO_BIN_EXE_priboot"))
        .args(["score", "--format", "json"])
        .arg(&results)
        .output()
        .unwrap();
    let scored: serde_json::Value = serde_json::from_slice(&scored.stdout).unwrap();
    assert_eq!(&scored["global"]["driving_score"]["mean"], recorded);
    std::fs::remove_dir_all(&dir).ok();
}
