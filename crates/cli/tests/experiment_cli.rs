//! `priboot experiment paper --scale tiny`: the torch-free pipeline end to end on generated
//! towns (one short route per split), the report's tables, and a rerun that keeps every step.

use std::process::Command;

fn run(dir: &std::path::Path) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_priboot"))
        .args([
            "experiment",
            "paper",
            "--scale",
            "tiny",
            "--jobs",
            "1",
            "-o",
        ])
        .arg(dir)
        .output()
        .expect("run priboot experiment");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn tiny_experiment_writes_the_report_and_resumes() {
    if cfg!(feature = "torch") {
        // The torch build would train three networks on CPU in a debug build (tens of
        // minutes); training and resume are tested in the model crate, the pipeline here in
        // the torch-free build.
        eprintln!("skipped in the torch build: it would train three networks");
        return;
    }
    let dir = std::env::temp_dir().join(format!("priboot-experiment-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (ok, stdout, stderr) = run(&dir);
    assert!(ok, "{stdout}\n{stderr}");
    for f in [
        "maps/GenTrain.xodr",
        "maps/GenVal.xodr",
        "routes/train_GenTrain.xml",
        "routes/val_GenVal.xml",
        "data/GenTrain/results.json",
        "eval/autopilot/GenVal.json",
        "eval/expert/GenVal.json",
        "eval/standstill/GenVal.json",
        "timing.json",
        "figures/ds_irs.png",
        "report.md",
    ] {
        assert!(dir.join(f).exists(), "{f} missing\n{stdout}");
    }
    let logs: Vec<_> = std::fs::read_dir(dir.join("data/GenTrain"))
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.path().extension().is_some_and(|x| x == "pdl"))
        .collect();
    assert_eq!(logs.len(), 2, "one demonstration log per training route");

    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    // The paper's table: DS, IRS, RC, IP and the infraction columns, per agent and town.
    for needle in [
        "## Driving scores on the validation routes",
        "| agent | town | DS | IRS | RC | IP | C.P | C.V | C.L | R.L | Stop | O.R km | R.D | Block | Y.E | S.T | M.S |",
        "| autopilot | GenVal |",
        "| expert | all |",
        "| standstill | GenVal |",
        "## Run time per agent step",
        "## Validation loss",
        "## Steps",
        "priboot eval --routes",
        "priboot collect --routes",
    ] {
        assert!(report.contains(needle), "no {needle:?} in\n{report}");
    }
    if !cfg!(feature = "torch") {
        assert!(
            report.contains("built without the `torch` feature")
                && report.contains("- PRIBOOT w/o aug: not evaluated"),
            "{report}"
        );
    }
    // The standstill agent never moves: RC 0, so DS 0, on its row.
    let row = report
        .lines()
        .find(|l| l.starts_with("| standstill | GenVal |"))
        .unwrap();
    let cells: Vec<&str> = row.split('|').map(str::trim).collect();
    assert_eq!((cells[3], cells[5]), ("0.0", "0.0"), "{row}");

    // A rerun keeps every finished step and redraws the same tables.
    let (ok, stdout2, stderr2) = run(&dir);
    assert!(ok, "{stdout2}\n{stderr2}");
    assert!(!stdout2.contains("[run ]"), "{stdout2}");
    assert!(
        stdout2.contains("[kept] eval-autopilot-GenVal"),
        "{stdout2}"
    );
    let report2 = std::fs::read_to_string(dir.join("report.md")).unwrap();
    let table = |r: &str| {
        r.lines()
            .filter(|l| l.starts_with("| autopilot") || l.starts_with("| expert"))
            .map(String::from)
            .collect::<Vec<_>>()
    };
    assert_eq!(table(&report), table(&report2));
    let _ = std::fs::remove_dir_all(&dir);
}
