//! The run-time table: milliseconds per agent step for the BEV, the network and the
//! control rules, timed on the frames of a validation driving log (the same snapshots the
//! agent saw in closed loop, replayed one by one, so every agent is timed on equal work).

use anyhow::Context;
use priboot_agents::priboot::{PribootAgent, StepInputs, WaypointPolicy};
use priboot_bev::{BevConfig, BevRenderer, Preset, RgbImage};
use priboot_drivelog::DriveLogReader;
use priboot_map::Map;
use serde_json::json;
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

/// Median, mean and 90th percentile of a sample, ms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stats {
    pub p50: f64,
    pub mean: f64,
    pub p90: f64,
}

impl Stats {
    pub fn of(v: &[f64]) -> Option<Stats> {
        if v.is_empty() {
            return None;
        }
        let mut s = v.to_vec();
        s.sort_by(f64::total_cmp);
        let q = |f: f64| s[((s.len() - 1) as f64 * f).round() as usize];
        Some(Stats {
            p50: q(0.5),
            mean: s.iter().sum::<f64>() / s.len() as f64,
            p90: q(0.9),
        })
    }
    fn json(&self) -> serde_json::Value {
        json!({ "p50": self.p50, "mean": self.mean, "p90": self.p90 })
    }
    fn from_json(v: &serde_json::Value) -> Option<Stats> {
        Some(Stats {
            p50: v["p50"].as_f64()?,
            mean: v["mean"].as_f64()?,
            p90: v["p90"].as_f64()?,
        })
    }
}

/// One timed agent: its network (policy) and its rules.
#[derive(Clone, Debug, PartialEq)]
pub struct AgentTiming {
    pub label: String,
    /// `None`: the policy is no network (the torch-free build times the rules with a
    /// constant policy), or it failed on these frames (`network_error`).
    pub network: Option<Stats>,
    /// Why the network could not be timed (its first error), if it could not.
    pub network_error: Option<String>,
    /// The agent reads the 14 BEV masks (the "w/ masks" network), not the RGB view.
    pub masks: bool,
    pub control: Stats,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Timing {
    pub log: String,
    pub frames: usize,
    /// The BEV as the agent gets it: `224×224` (the network view) or `1000×800`.
    pub bev_size: String,
    pub threads: String,
    pub bev: Stats,
    /// The 14-layer mask tensor at the network's size, when an agent reads it.
    pub bev_masks: Option<Stats>,
    pub agents: Vec<AgentTiming>,
}

/// An agent step with its policy and rule times (ms).
pub trait TimedStep {
    fn label(&self) -> String;
    fn is_network(&self) -> bool;
    /// The agent reads the BEV masks instead of the RGB view.
    fn wants_masks(&self) -> bool;
    fn timed_step(&mut self, input: &StepInputs<'_>) -> StepTimes;
}

/// One timed step: policy and rule times (ms), and the policy's error when it failed (its
/// time is then that of the error path, not of a forward pass).
pub struct StepTimes {
    pub policy_ms: f64,
    pub control_ms: f64,
    pub policy_error: Option<String>,
}

pub struct Timed<P: WaypointPolicy> {
    pub label: String,
    pub network: bool,
    pub agent: PribootAgent<P>,
}

impl<P: WaypointPolicy> TimedStep for Timed<P> {
    fn label(&self) -> String {
        self.label.clone()
    }
    fn is_network(&self) -> bool {
        self.network
    }
    fn wants_masks(&self) -> bool {
        priboot_sim::Agent::bev_view(&self.agent) == priboot_sim::BevView::NetworkMasks
    }
    fn timed_step(&mut self, input: &StepInputs<'_>) -> StepTimes {
        self.agent.step_with(input);
        let d = self
            .agent
            .last_debug()
            .expect("step_with always records the step");
        StepTimes {
            policy_ms: d.policy_ms,
            control_ms: d.control_ms,
            policy_error: self.agent.policy_error().map(|e| e.to_string()),
        }
    }
}

/// Times the BEV on up to `frames` frames of `log` (town map from `maps`) and every agent
/// of `agents` on each rendered BEV.
pub fn measure(
    log: &Path,
    maps: &Path,
    frames: usize,
    agents: &mut [Box<dyn TimedStep>],
) -> anyhow::Result<Timing> {
    let mut reader =
        DriveLogReader::open(log).with_context(|| format!("opening {}", log.display()))?;
    let town = reader.header().town.clone();
    let map_path = maps.join(format!("{town}.xodr"));
    let map =
        Map::from_file(&map_path).with_context(|| format!("loading {}", map_path.display()))?;
    let mut renderer = BevRenderer::new(&map, BevConfig::new(Preset::Faithful));
    let mut img = RgbImage::new(priboot_bev::FULL_COLS, priboot_bev::FULL_ROWS);
    let network_view = {
        use priboot_sim::Agent;
        PribootAgent::new(priboot_agents::priboot::ConstantPolicy::straight(0.0))
            .wants_network_bev()
    };
    // The masks only when some agent reads them (timed apart: a different drawing).
    let wants_masks = agents.iter().any(|a| a.wants_masks());
    let mut mask_ms = Vec::new();
    let mut masks = Vec::new();
    let mut bev_ms = Vec::new();
    let mut times: Vec<(Vec<f64>, Vec<f64>)> = agents.iter().map(|_| Default::default()).collect();
    let mut errors: Vec<Option<String>> = agents.iter().map(|_| None).collect();
    while bev_ms.len() < frames {
        let Some(f) = reader
            .next_frame()
            .with_context(|| format!("reading {}", log.display()))?
        else {
            break;
        };
        // The view the PRIBOOT agent is given in closed loop (`wants_network_bev`).
        let t0 = Instant::now();
        if network_view {
            img = renderer.render_network_rgb(&f.snapshot);
        } else {
            renderer.render_rgb_into(&f.snapshot, &mut img);
        }
        bev_ms.push(t0.elapsed().as_secs_f64() * 1e3);
        if wants_masks {
            let t0 = Instant::now();
            masks = renderer.render_mask_tensor(&f.snapshot);
            mask_ms.push(t0.elapsed().as_secs_f64() * 1e3);
        }
        let input = StepInputs {
            speed_mps: f.snapshot.ego.velocity.x.hypot(f.snapshot.ego.velocity.y),
            // The values do not change the work done; the log's raw measurements would
            // need the dataset's conversion.
            measurements: [0.0; 11],
            bev: Some(&img),
            masks: wants_masks.then_some(masks.as_slice()),
            snapshot: &f.snapshot,
            light: None,
        };
        for ((a, t), err) in agents.iter_mut().zip(&mut times).zip(&mut errors) {
            let st = a.timed_step(&input);
            t.0.push(st.policy_ms);
            t.1.push(st.control_ms);
            if let Some(e) = st.policy_error {
                err.get_or_insert(e);
            }
        }
    }
    let bev =
        Stats::of(&bev_ms).with_context(|| format!("{}: no frames to time", log.display()))?;
    let agents = agents
        .iter()
        .zip(&times)
        .zip(errors)
        .map(|((a, (p, c)), network_error)| AgentTiming {
            label: a.label(),
            // A policy that failed is not timed: its error path is no forward pass.
            network: if a.is_network() && network_error.is_none() {
                Stats::of(p)
            } else {
                None
            },
            network_error,
            masks: a.wants_masks(),
            control: Stats::of(c).expect("as many as the BEV times"),
        })
        .collect();
    Ok(Timing {
        log: log.display().to_string(),
        frames: bev_ms.len(),
        bev_size: format!("{}×{}", img.width, img.height),
        threads: std::thread::available_parallelism()
            .map(|n| n.to_string())
            .unwrap_or_else(|_| "?".into()),
        bev,
        bev_masks: Stats::of(&mask_ms),
        agents,
    })
}

impl Timing {
    pub fn to_json(&self) -> serde_json::Value {
        json!({
            "log": self.log,
            "frames": self.frames,
            "bev_size": self.bev_size,
            "cores": self.threads,
            "bev_ms": self.bev.json(),
            "bev_masks_ms": self.bev_masks.map(|s| s.json()),
            "agents": self.agents.iter().map(|a| json!({
                "label": a.label,
                "network_ms": a.network.map(|s| s.json()),
                "network_error": a.network_error,
                "masks": a.masks,
                "control_ms": a.control.json(),
            })).collect::<Vec<_>>(),
        })
    }

    pub fn from_json(v: &serde_json::Value) -> Option<Timing> {
        let agents = v["agents"]
            .as_array()?
            .iter()
            .map(|a| {
                Some(AgentTiming {
                    label: a["label"].as_str()?.to_string(),
                    network: Stats::from_json(&a["network_ms"]),
                    network_error: a["network_error"].as_str().map(str::to_string),
                    // Files written before the masks were timed have no such field.
                    masks: a["masks"].as_bool().unwrap_or(false),
                    control: Stats::from_json(&a["control_ms"])?,
                })
            })
            .collect::<Option<Vec<_>>>()?;
        Some(Timing {
            log: v["log"].as_str()?.to_string(),
            frames: v["frames"].as_u64()? as usize,
            bev_size: v["bev_size"].as_str()?.to_string(),
            threads: v["cores"].as_str()?.to_string(),
            bev: Stats::from_json(&v["bev_ms"])?,
            bev_masks: Stats::from_json(&v["bev_masks_ms"]),
            agents,
        })
    }

    /// The run-time table: ms per step, p50 (mean, p90).
    pub fn markdown(&self) -> String {
        let f = |s: &Stats| format!("{:.2} ({:.2}, {:.2})", s.p50, s.mean, s.p90);
        let mut md = String::new();
        let _ = writeln!(
            md,
            "| agent | BEV | network | control | BEV + network + control (p50 sum) |"
        );
        let _ = writeln!(md, "|---|---:|---:|---:|---:|");
        for a in &self.agents {
            let net = match (&a.network, &a.network_error) {
                (Some(s), _) => f(s),
                (None, Some(e)) => format!("not measured: {e}"),
                (None, None) => "not measured".into(),
            };
            let bev = match (a.masks, &self.bev_masks) {
                (true, Some(m)) => m,
                _ => &self.bev,
            };
            let sum = bev.p50 + a.network.map(|s| s.p50).unwrap_or(0.0) + a.control.p50;
            let _ = writeln!(
                md,
                "| {} | {} | {net} | {} | {:.2}{} |",
                a.label,
                f(bev),
                f(&a.control),
                sum,
                if a.network.is_none() {
                    " (no network)"
                } else {
                    ""
                }
            );
        }
        let _ = writeln!(
            md,
            "\nMilliseconds per step, p50 (mean, p90), over {} frames of `{}` replayed one by one \
             ({} cores; BEV: the {} RGB view the PRIBOOT agent is given{}; network: resize, crop, normalise and the \
             forward pass; control: the PRIBOOT rules, hazards and PID). Timings are wall clock \
             on a machine shared with other work.\n",
            self.frames,
            self.log,
            self.threads,
            self.bev_size,
            if self.bev_masks.is_some() {
                ", or the 14 masks at 224×224 for the network that reads them"
            } else {
                ""
            }
        );
        md
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use priboot_agents::priboot::{
        BevInput, ConstantPolicy, PolicyError, PolicyInput, PolicyOutput, WaypointPolicy,
    };
    use priboot_drivelog::{synth, DriveLogWriter};

    /// Reads the masks, checks their shape, answers straight ahead.
    struct MaskPolicy;
    impl WaypointPolicy for MaskPolicy {
        fn input(&self) -> PolicyInput {
            PolicyInput::Masks
        }
        fn predict(
            &mut self,
            bev: &BevInput<'_>,
            m: &[f32; 11],
        ) -> Result<PolicyOutput, PolicyError> {
            assert_eq!(bev.masks.map(<[f32]>::len), Some(14 * 224 * 224));
            ConstantPolicy::straight(4.0).predict(bev, m)
        }
    }

    /// Always fails.
    struct Broken;
    impl WaypointPolicy for Broken {
        fn predict(
            &mut self,
            _: &BevInput<'_>,
            _: &[f32; 11],
        ) -> Result<PolicyOutput, PolicyError> {
            Err(PolicyError("broken on purpose".into()))
        }
    }

    #[test]
    fn the_masks_network_is_timed_on_masks_and_a_failing_one_is_not_timed() {
        let maps = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/maps");
        let dir = std::env::temp_dir().join(format!("priboot-timing-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let log = dir.join("route_0.pdl");
        let h = synth::header(200);
        let mut w = DriveLogWriter::create(&log, &h).unwrap();
        for k in 0..6 {
            w.write(&synth::frame(&h, k, 3)).unwrap();
        }
        w.finish().unwrap();
        fn timed<P: WaypointPolicy + 'static>(label: &str, p: P) -> Box<dyn TimedStep> {
            Box::new(Timed {
                label: label.into(),
                network: true,
                agent: PribootAgent::new(p),
            })
        }
        let mut agents = vec![
            timed("rgb", ConstantPolicy::straight(4.0)),
            timed("masks", MaskPolicy),
            timed("broken", Broken),
        ];
        let t = measure(&log, &maps, 5, &mut agents).unwrap();
        std::fs::remove_dir_all(&dir).ok();
        assert_eq!(t.frames, 5);
        assert!(t.bev_masks.is_some());
        let [rgb, masks, broken] = &t.agents[..] else {
            panic!("three agents: {:?}", t.agents)
        };
        assert!(!rgb.masks && rgb.network.is_some() && rgb.network_error.is_none());
        assert!(masks.masks && masks.network.is_some() && masks.network_error.is_none());
        assert_eq!(broken.network, None);
        assert_eq!(
            broken.network_error.as_deref(),
            Some("policy: broken on purpose")
        );
    }

    #[test]
    fn stats_and_json_round_trip() {
        let s = Stats::of(&[3.0, 1.0, 2.0, 10.0]).unwrap();
        assert_eq!(s.p50, 3.0);
        assert_eq!(s.mean, 4.0);
        assert!(Stats::of(&[]).is_none());
        let t = Timing {
            log: "a.pdl".into(),
            frames: 4,
            bev_size: "224×224".into(),
            threads: "2".into(),
            bev: s,
            bev_masks: Some(Stats::of(&[5.0]).unwrap()),
            agents: vec![
                AgentTiming {
                    label: "x".into(),
                    network: None,
                    network_error: None,
                    masks: false,
                    control: s,
                },
                AgentTiming {
                    label: "m".into(),
                    network: None,
                    network_error: Some("the observation carries no BEV masks".into()),
                    masks: true,
                    control: s,
                },
            ],
        };
        assert_eq!(Timing::from_json(&t.to_json()), Some(t.clone()));
        let md = t.markdown();
        assert!(
            md.contains("| x | 3.00 (4.00, 10.00) | not measured |"),
            "{md}"
        );
        assert!(
            md.contains(
                "| m | 5.00 (5.00, 5.00) | not measured: the observation carries no BEV masks |"
            ),
            "{md}"
        );
    }
}
