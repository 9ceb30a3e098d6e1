//! Per-scenario judgement of an evaluation: did the agent get through each scenario instance
//! cleanly? The table `priboot eval --scenario-table` writes (success rate per type).
//!
//! An instance **succeeds** when it triggered, ended by its own end condition (not by its
//! ScenarioTimeout, not by the route failing first) or was still running when the ego
//! completed the route (Bench2Drive's short routes end before T_Junction's 200 m or
//! ControlLoss's 110 m do; the ego got through), and no infraction was raised from its
//! trigger to one second after its end. Route-level judgements that are not tied to a moment
//! (outside-route-lanes percentage, minimum-speed checkpoints) are not counted against it.

use crate::scenario::ScenarioOutcome;
use priboot_criteria::Infraction;
use priboot_scoring::InfractionKind;
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// Seconds after a scenario's end during which infractions still count against it.
pub const GRACE_S: f64 = 1.0;

/// How one instance went.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioResult {
    pub name: String,
    pub scenario_type: String,
    pub triggered: bool,
    /// Ended by its own end condition (or timed out) before the route ended, or was still
    /// running when the ego completed the route.
    pub ended: bool,
    pub timed_out: bool,
    /// Infractions raised while it ran (kinds), in order.
    pub infractions: Vec<InfractionKind>,
}

impl ScenarioResult {
    pub fn succeeded(&self) -> bool {
        self.triggered && self.ended && !self.timed_out && self.infractions.is_empty()
    }
}

fn attributable(kind: InfractionKind) -> bool {
    !matches!(
        kind,
        InfractionKind::OutsideRouteLanes | InfractionKind::MinSpeed
    )
}

/// Judges every acting instance of one route run.
pub fn judge(outcomes: &[ScenarioOutcome], infractions: &[Infraction]) -> Vec<ScenarioResult> {
    outcomes
        .iter()
        .filter(|o| o.error.is_none())
        .map(|o| {
            let mut hits = Vec::new();
            if let Some(t0) = o.triggered_s {
                let t1 = o.ended_s.map_or(f64::INFINITY, |t| t + GRACE_S);
                hits.extend(
                    infractions
                        .iter()
                        .filter(|i| attributable(i.kind))
                        .filter(|i| i.game_time_s >= t0 - 1e-9 && i.game_time_s <= t1)
                        .map(|i| i.kind),
                );
            }
            ScenarioResult {
                name: o.name.clone(),
                scenario_type: o.scenario_type.clone(),
                triggered: o.triggered_s.is_some(),
                ended: o.ended_s.is_some() || o.route_completed,
                timed_out: o.timed_out,
                infractions: hits,
            }
        })
        .collect()
}

/// Totals of one scenario type.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TypeStats {
    /// Instances that acted (set up on the map).
    pub instances: usize,
    pub triggered: usize,
    pub succeeded: usize,
    pub timed_out: usize,
    /// Instances with at least one collision while they ran.
    pub with_collision: usize,
    /// Infractions raised while instances of this type ran, by kind.
    pub infractions: BTreeMap<InfractionKind, usize>,
}

impl TypeStats {
    /// Succeeded / triggered (`None` when none triggered).
    pub fn success_rate(&self) -> Option<f64> {
        (self.triggered > 0).then(|| self.succeeded as f64 / self.triggered as f64)
    }
}

/// Totals per scenario type, by type name.
pub fn table<'a>(
    results: impl IntoIterator<Item = &'a ScenarioResult>,
) -> BTreeMap<String, TypeStats> {
    let mut t: BTreeMap<String, TypeStats> = BTreeMap::new();
    for r in results {
        let s = t.entry(r.scenario_type.clone()).or_default();
        s.instances += 1;
        s.triggered += r.triggered as usize;
        s.succeeded += r.succeeded() as usize;
        s.timed_out += r.timed_out as usize;
        let collided = r.infractions.iter().any(|k| {
            matches!(
                k,
                InfractionKind::CollisionLayout
                    | InfractionKind::CollisionPedestrian
                    | InfractionKind::CollisionVehicle
            )
        });
        s.with_collision += collided as usize;
        for k in &r.infractions {
            *s.infractions.entry(*k).or_default() += 1;
        }
    }
    t
}

/// The table as Markdown, with a header line saying what produced it.
pub fn markdown(table: &BTreeMap<String, TypeStats>, agent: &str, source: &str) -> String {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "Scenario outcomes of `{agent}` on {source}. Success = triggered, ended by its own end \
         condition (or still running when the route was completed), no ScenarioTimeout, and no infraction from its trigger to {GRACE_S} s after \
         its end (outside-lanes and min-speed are route-level and not counted).\n"
    );
    let _ = writeln!(
        md,
        "| scenario type | instances | triggered | succeeded | success rate | timed out | with collision | infractions while running |"
    );
    let _ = writeln!(md, "|---|---:|---:|---:|---:|---:|---:|---|");
    let mut total = TypeStats::default();
    for (name, s) in table {
        total.instances += s.instances;
        total.triggered += s.triggered;
        total.succeeded += s.succeeded;
        total.timed_out += s.timed_out;
        total.with_collision += s.with_collision;
        let inf = s
            .infractions
            .iter()
            .map(|(k, n)| format!("{} {n}", k.json_key()))
            .collect::<Vec<_>>()
            .join(", ");
        let _ = writeln!(
            md,
            "| {name} | {} | {} | {} | {} | {} | {} | {} |",
            s.instances,
            s.triggered,
            s.succeeded,
            s.success_rate()
                .map_or("-".to_string(), |r| format!("{:.0} %", 100.0 * r)),
            s.timed_out,
            s.with_collision,
            if inf.is_empty() { "-".into() } else { inf }
        );
    }
    let _ = writeln!(
        md,
        "| **all** | {} | {} | {} | {} | {} | {} | |",
        total.instances,
        total.triggered,
        total.succeeded,
        total
            .success_rate()
            .map_or("-".to_string(), |r| format!("{:.0} %", 100.0 * r)),
        total.timed_out,
        total.with_collision
    );
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    fn outcome(t0: Option<f64>, t1: Option<f64>, timed_out: bool) -> ScenarioOutcome {
        ScenarioOutcome {
            name: "Accident_1".into(),
            scenario_type: "Accident".into(),
            built_s: Some(0.0),
            triggered_s: t0,
            ended_s: t1,
            timed_out,
            error: None,
            route_completed: false,
        }
    }

    fn inf(kind: InfractionKind, t: f64) -> Infraction {
        Infraction {
            kind,
            message: String::new(),
            percentage: None,
            location: None,
            game_time_s: t,
        }
    }

    #[test]
    fn only_infractions_inside_the_window_count() {
        let o = [outcome(Some(10.0), Some(20.0), false)];
        let clean = judge(&o, &[inf(InfractionKind::CollisionVehicle, 5.0)]);
        assert!(clean[0].succeeded());
        let hit = judge(&o, &[inf(InfractionKind::CollisionVehicle, 20.5)]);
        assert!(!hit[0].succeeded());
        let route_level = judge(&o, &[inf(InfractionKind::MinSpeed, 15.0)]);
        assert!(route_level[0].succeeded());
    }

    #[test]
    fn timeouts_and_unreached_instances_are_not_successes() {
        let r = judge(
            &[
                outcome(Some(1.0), Some(241.0), true),
                outcome(None, None, false),
                outcome(Some(1.0), None, false),
            ],
            &[],
        );
        assert!(r.iter().all(|x| !x.succeeded()));
        let t = table(&r);
        let s = &t["Accident"];
        assert_eq!((s.instances, s.triggered, s.timed_out), (3, 2, 1));
        assert_eq!(s.success_rate(), Some(0.0));
        assert!(markdown(&t, "autopilot", "x").contains("| Accident | 3 | 2 | 0 | 0 % | 1 |"));
    }

    #[test]
    fn running_at_route_completion_counts_as_got_through_unless_an_infraction() {
        let mut o = outcome(Some(1.0), None, false);
        o.route_completed = true;
        assert!(judge(std::slice::from_ref(&o), &[])[0].succeeded());
        let hit = judge(&[o], &[inf(InfractionKind::CollisionLayout, 30.0)]);
        assert!(!hit[0].succeeded());
    }
}
