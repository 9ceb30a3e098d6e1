//! Driving logs of simulated routes: a [`TickObserver`] that writes every tick as one
//! `.pdl` frame (the snapshot the agent saw, its control and measurements, the infractions
//! and scenario starts/ends of that tick). What `priboot collect` writes.

use crate::runner::{TickObserver, TickRecord};
use priboot_drivelog::{
    Control as LogControl, DriveFrame, DriveLogError, DriveLogWriter, Event, LogHeader,
    Measurements, RoutePoint as LogRoutePoint,
};
use priboot_routes::{RoutePoint, ScenarioConfig};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// Writes one route's log, frame by frame. Errors are kept and returned by [`Self::finish`]
/// (an observer cannot fail mid-route).
pub struct LogRecorder {
    path: PathBuf,
    writer: Option<DriveLogWriter<BufWriter<File>>>,
    error: Option<DriveLogError>,
    running: Vec<(String, String, String)>,
    /// Reused between ticks (its allocations).
    frame: Option<DriveFrame>,
}

impl LogRecorder {
    /// Creates `path` with a header naming the town, route, agent, the dense route and the
    /// route's scenario instances (name and type, in `extra.scenarios`).
    pub fn create(
        path: &Path,
        town: &str,
        route_id: &str,
        agent: &str,
        route: &[RoutePoint],
        scenarios: &[ScenarioConfig],
    ) -> Result<LogRecorder, DriveLogError> {
        let mut header = LogHeader::new(town, "priboot-sim");
        header.route_id = route_id.to_string();
        header.agent = agent.to_string();
        header.route = route
            .iter()
            .map(|p| {
                let l = p.location();
                LogRoutePoint {
                    x: l.x,
                    y: l.y,
                    z: l.z,
                    option: p.option as i8,
                }
            })
            .collect();
        let list: Vec<serde_json::Value> = scenarios
            .iter()
            .map(|s| serde_json::json!({"name": s.name, "type": s.scenario_type}))
            .collect();
        header
            .extra
            .insert("scenarios".into(), serde_json::Value::Array(list));
        let writer = DriveLogWriter::create(path, &header)?;
        Ok(LogRecorder {
            path: path.to_path_buf(),
            writer: Some(writer),
            error: None,
            running: Vec::new(),
            frame: None,
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Frames written so far.
    pub fn frames(&self) -> u64 {
        self.writer.as_ref().map_or(0, |w| w.frames())
    }

    /// Closes the log (last block and end marker); returns frames and bytes written, or
    /// the first error of the route.
    pub fn finish(mut self) -> Result<(u64, u64), DriveLogError> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        let w = self.writer.take().expect("writer present until finish");
        let frames = w.frames();
        w.finish()?;
        let bytes = std::fs::metadata(&self.path).map(|m| m.len()).unwrap_or(0);
        Ok((frames, bytes))
    }
}

impl TickObserver for LogRecorder {
    fn on_tick(&mut self, r: &TickRecord<'_>) {
        if self.error.is_some() {
            return;
        }
        let f = self.frame.get_or_insert_with(|| DriveFrame {
            snapshot: r.snapshot.clone(),
            control: LogControl::default(),
            measurements: Measurements::default(),
            events: Vec::new(),
        });
        f.snapshot.clone_from(r.snapshot);
        f.control = LogControl {
            steer: r.control.steer,
            throttle: r.control.throttle,
            brake: r.control.brake,
            hand_brake: r.control.hand_brake,
            reverse: r.control.reverse,
        };
        f.measurements = Measurements {
            speed_mps: r.speed_mps,
            speed_limit_kmh: Some(r.speed_limit_kmh),
            blocked_time_s: r.block_time_s,
            target_point: Some(r.target_point),
            command: r.command as i8,
        };
        f.events.clear();
        for inf in r.events {
            f.events.push(Event {
                kind: inf.kind.json_key().to_string(),
                other_actor_id: None,
                detail: inf.message.clone(),
            });
        }
        // Scenario starts and ends, by name, so datasets can tell what was going on.
        for s in r.scenarios {
            if !self.running.iter().any(|o| o.0 == s.0) {
                f.events.push(Event {
                    kind: "scenario_start".into(),
                    other_actor_id: None,
                    detail: format!("{} ({})", s.0, s.1),
                });
            }
        }
        for s in &self.running {
            if !r.scenarios.iter().any(|o| o.0 == s.0) {
                f.events.push(Event {
                    kind: "scenario_end".into(),
                    other_actor_id: None,
                    detail: format!("{} ({})", s.0, s.1),
                });
            }
        }
        self.running.clear();
        self.running.extend_from_slice(r.scenarios);
        if let (Some(w), Some(f)) = (self.writer.as_mut(), self.frame.as_ref()) {
            if let Err(e) = w.write(f) {
                self.error = Some(e);
            }
        }
    }
}
