//! Resumable steps: each step leaves a stamp (`steps/<name>.json`: the command that ran and
//! its wall time) once it has finished; a later run with the stamp present skips the step.

use anyhow::Context;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// How a step went in this run.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    Ran,
    /// Its stamp was there: kept from an earlier run.
    Kept,
    /// Not run, with why.
    NotRun(String),
}

/// One step as the report lists it.
#[derive(Clone, Debug)]
pub struct StepRecord {
    pub name: String,
    pub command: String,
    /// Wall time of the run that produced the output (also for kept steps).
    pub seconds: Option<f64>,
    pub outcome: Outcome,
}

pub struct Steps {
    dir: PathBuf,
    pub records: Vec<StepRecord>,
}

impl Steps {
    pub fn new(dir: &Path) -> anyhow::Result<Steps> {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        Ok(Steps {
            dir: dir.to_path_buf(),
            records: Vec::new(),
        })
    }

    fn stamp(&self, name: &str) -> PathBuf {
        self.dir.join(format!("{name}.json"))
    }

    /// Whether `name` has finished in this or an earlier run.
    pub fn done(&self, name: &str) -> bool {
        self.stamp(name).exists()
    }

    /// Runs `f` unless the step's stamp exists; stamps it when `f` succeeds.
    pub fn run(
        &mut self,
        name: &str,
        command: &str,
        f: impl FnOnce() -> anyhow::Result<()>,
    ) -> anyhow::Result<()> {
        let stamp = self.stamp(name);
        if stamp.exists() {
            let text = std::fs::read_to_string(&stamp)
                .with_context(|| format!("reading {}", stamp.display()))?;
            let v: serde_json::Value = serde_json::from_str(&text).with_context(|| {
                format!("{}: not a step stamp (delete it to rerun)", stamp.display())
            })?;
            println!("[kept] {name}");
            self.records.push(StepRecord {
                name: name.into(),
                command: v["command"].as_str().unwrap_or(command).to_string(),
                seconds: v["seconds"].as_f64(),
                outcome: Outcome::Kept,
            });
            return Ok(());
        }
        println!("[run ] {name}: {command}");
        let t0 = Instant::now();
        f().with_context(|| format!("step {name} ({command})"))?;
        let seconds = t0.elapsed().as_secs_f64();
        let v = json!({ "name": name, "command": command, "seconds": seconds });
        std::fs::write(&stamp, serde_json::to_string_pretty(&v)? + "\n")
            .with_context(|| format!("writing {}", stamp.display()))?;
        self.records.push(StepRecord {
            name: name.into(),
            command: command.into(),
            seconds: Some(seconds),
            outcome: Outcome::Ran,
        });
        Ok(())
    }

    /// Records a step that this run cannot do.
    pub fn not_run(&mut self, name: &str, command: &str, why: &str) {
        println!("[skip] {name}: {why}");
        self.records.push(StepRecord {
            name: name.into(),
            command: command.into(),
            seconds: None,
            outcome: Outcome::NotRun(why.into()),
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stamped_step_is_skipped_and_keeps_its_command() {
        let dir = std::env::temp_dir().join(format!("priboot-steps-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let mut s = Steps::new(&dir).unwrap();
        let mut runs = 0;
        s.run("a", "priboot x", || {
            runs += 1;
            Ok(())
        })
        .unwrap();
        // A failing step leaves no stamp.
        assert!(s.run("b", "priboot y", || anyhow::bail!("no")).is_err());
        let mut s = Steps::new(&dir).unwrap();
        s.run("a", "other", || {
            runs += 1;
            Ok(())
        })
        .unwrap();
        assert_eq!(runs, 1);
        assert_eq!(s.records[0].outcome, Outcome::Kept);
        assert_eq!(s.records[0].command, "priboot x");
        assert!(!s.done("b"));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
