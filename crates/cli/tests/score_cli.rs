//! `priboot score` as a user runs it.

use std::process::Command;

const PDM: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/data/results/b2d_pdm_lite_eval_bench2drive220_0.json"
);
const TFPP: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/data/results/b2d_tfpp_eval_bench2drive220_0.json"
);

fn priboot(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_priboot"))
        .args(args)
        .output()
        .expect("run priboot")
}

fn temp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("priboot-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn table_shows_the_files_global_record_to_the_last_digit() {
    let out = priboot(&["score", PDM]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let row = text
        .lines()
        .find(|l| l.starts_with("all routes"))
        .expect("score row");
    let cells: Vec<&str> = row.split_whitespace().collect();
    // all routes | DS | IRS | RC | IP | ...
    assert_eq!(cells[2], "99.285864", "{row}");
    assert_eq!(cells[4], "100.0", "{row}");
    assert_eq!(cells[5], "0.992859", "{row}");
    assert!(text.contains("penalties: bench2drive (auto)"), "{text}");
}

#[test]
fn json_and_csv_formats_parse() {
    let out = priboot(&["score", TFPP, "--format", "json", "--per-route"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["global"]["driving_score"]["mean"], 89.467693);
    assert_eq!(v["routes"].as_array().unwrap().len(), 28);
    let out = priboot(&["score", TFPP, "--format", "csv"]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.starts_with(",DS,IRS,RC,IP,C.P,C.V,C.L,R.L,Stop,O.R km,R.D,Block,Y.E,S.T,M.S,R.T\n")
    );
}

#[test]
fn written_results_score_the_same() {
    let merged = temp("rescored.json");
    let m = merged.to_str().unwrap();
    let out = priboot(&[
        "score",
        TFPP,
        "--penalties",
        "lb2.0",
        "-o",
        m,
        "--format",
        "json",
    ]);
    assert!(out.status.success());
    let first: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let again = priboot(&["score", m, "--penalties", "lb2.0", "--format", "json"]);
    let second: serde_json::Value = serde_json::from_slice(&again.stdout).unwrap();
    assert_eq!(first["global"], second["global"]);
}

#[test]
fn bad_input_is_one_line_and_exit_code_2() {
    let bad = temp("truncated.json");
    let text = std::fs::read_to_string(PDM).unwrap();
    std::fs::write(&bad, &text[..text.len() / 3]).unwrap();
    let out = priboot(&["score", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("truncated.json") && err.contains("truncated"),
        "{err}"
    );

    let out = priboot(&["score", PDM, "--penalties", "lb9"]);
    assert_eq!(out.status.code(), Some(2));
    let out = priboot(&["score", PDM, TFPP]);
    assert_eq!(out.status.code(), Some(2), "duplicate routes across shards");
    let out = priboot(&["score", "/nonexistent/results.json"]);
    assert_eq!(out.status.code(), Some(2));
}
