//! CARLA recorder files (`.log`) to priboot driving logs: the recording is replayed into a
//! world state, resampled to 20 Hz (poses interpolated, velocities recorded or derived),
//! blueprints mapped to BEV classes, traffic lights matched to the map's signals, and the
//! hero's path turned into the route. Controls come from the recording or, with a
//! Leaderboard `log.json`, from its records aligned by the ego's pose.

pub mod keyframe;
pub mod lights;
pub mod logjson;
pub mod resample;
pub mod route;

use crate::error::DriveLogError;
use crate::schema::{Control, DriveFrame, Event, LogHeader, Measurements, RoutePoint};
use crate::writer::DriveLogWriter;
use keyframe::{key_frame, KeyFrame};
use lights::LightMatcher;
use logjson::{Alignment, LogJson};
use priboot_carla_log::{Frame, LogError, LogReader, WorldState};
use priboot_map::{LaneType, Location, Map};
use priboot_snapshot::{Vec3, WorldSnapshot};
use route::{driven_route, target, RouteTracker, ROUTE_AHEAD};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Import settings.
#[derive(Debug, Clone)]
pub struct ImportOptions {
    /// Output frame rate (priboot logs are 20 Hz).
    pub fps: f64,
    /// Keep `static.prop.*` actors that the BEV does not draw (benches, plants, meshes).
    pub keep_static_props: bool,
    /// Lights farther than this from the ego are left out of a frame, metres (the BEV sees
    /// about 70 m ahead and 40 m to the side).
    pub light_radius_m: f64,
    /// The Leaderboard's `log.json` with the ego's controls.
    pub log_json: Option<PathBuf>,
    /// Written to the header's `agent`.
    pub agent: String,
    /// Use the velocities the recording has (CARLA's additional data); `false` derives every
    /// velocity from the poses, as for recordings without them.
    pub use_recorded_velocities: bool,
}

impl Default for ImportOptions {
    fn default() -> Self {
        ImportOptions {
            fps: 20.0,
            keep_static_props: false,
            light_radius_m: 80.0,
            log_json: None,
            agent: String::new(),
            use_recorded_velocities: true,
        }
    }
}

#[derive(Debug, Error)]
pub enum ImportError {
    #[error("{file}: {source}")]
    Recorder { file: String, source: LogError },
    #[error("{file}: no hero vehicle (role_name = hero) in the recording")]
    NoHero { file: String },
    #[error("{file}: {detail}")]
    LogJson { file: String, detail: String },
    #[error(transparent)]
    Write(#[from] DriveLogError),
}

/// What an import did.
#[derive(Debug, Clone, Default)]
pub struct ImportReport {
    pub recorder_frames: u64,
    /// Smallest and largest step between recorder frames, seconds.
    pub recorder_step_s: (f64, f64),
    pub frames: u64,
    pub duration_s: f64,
    pub hero_id: u64,
    pub hero_type: String,
    /// Most actors skipped in one recorder frame for being parked underground.
    pub underground_max: usize,
    /// Actor velocities derived from poses (the file had none), over all output frames.
    pub derived_velocities: u64,
    /// Recorded light actors seen, and how many matched a map traffic light.
    pub lights_seen: usize,
    pub lights_matched: usize,
    /// Largest distance between a recorded light and the map pole it matched, metres.
    pub lights_max_match_m: f64,
    /// `log.json`, `recorder` or `none`.
    pub control_source: String,
    pub alignment: Option<Alignment>,
    pub route_points: usize,
    pub warnings: Vec<String>,
}

/// A prepared import: the first pass (hero path, route, `log.json` alignment) is done and
/// the header is known; [`CarlaImport::run`] makes the frames.
pub struct CarlaImport<'m> {
    path: PathBuf,
    map: &'m Map,
    opts: ImportOptions,
    header: LogHeader,
    /// Per output frame, the control from `log.json`.
    json_controls: Option<Vec<Option<Control>>>,
    report: ImportReport,
}

fn recorder_err(path: &Path) -> impl Fn(LogError) -> ImportError {
    let file = path.display().to_string();
    move |source| ImportError::Recorder {
        file: file.clone(),
        source,
    }
}

/// Linear interpolation of a (time, position) series at `t` (clamped at the ends).
fn position_at(series: &[(f64, Vec3)], t: f64) -> Vec3 {
    let i = series.partition_point(|(s, _)| *s <= t);
    if i == 0 {
        return series[0].1;
    }
    if i >= series.len() {
        return series[series.len() - 1].1;
    }
    let ((ta, a), (tb, b)) = (series[i - 1], series[i]);
    let f = if tb > ta { (t - ta) / (tb - ta) } else { 1.0 };
    Vec3::new(
        a.x + (b.x - a.x) * f,
        a.y + (b.y - a.y) * f,
        a.z + (b.z - a.z) * f,
    )
}

impl<'m> CarlaImport<'m> {
    /// First pass over the recording.
    pub fn prepare(
        path: impl AsRef<Path>,
        map: &'m Map,
        opts: ImportOptions,
    ) -> Result<Self, ImportError> {
        let path = path.as_ref().to_path_buf();
        let err = recorder_err(&path);
        let mut reader = LogReader::open(&path).map_err(&err)?;
        let recorded_map = reader.header().map.clone();
        let date = reader.header().date_unix_s;
        let mut world = WorldState::new();
        let mut frame = Frame::default();
        let mut hero_path: Vec<(f64, Vec3)> = Vec::new();
        let mut report = ImportReport {
            recorder_step_s: (f64::INFINITY, 0.0),
            ..ImportReport::default()
        };
        let mut last_t: Option<f64> = None;
        while reader.read_frame(&mut frame).map_err(&err)? {
            world.apply(&frame);
            report.recorder_frames += 1;
            if let Some(t) = last_t {
                let dt = frame.elapsed_s - t;
                report.recorder_step_s.0 = report.recorder_step_s.0.min(dt);
                report.recorder_step_s.1 = report.recorder_step_s.1.max(dt);
            }
            last_t = Some(frame.elapsed_s);
            if let Some(h) = world.hero() {
                if report.hero_type.is_empty() {
                    report.hero_id = h.id as u64;
                    report.hero_type = h.blueprint.clone();
                }
                let l = h.location_m;
                if hero_path.last().is_none_or(|(t, _)| frame.elapsed_s > *t) {
                    hero_path.push((
                        frame.elapsed_s,
                        Vec3::new(l.x as f64, l.y as f64, l.z as f64),
                    ));
                }
            }
        }
        if hero_path.is_empty() {
            return Err(ImportError::NoHero {
                file: path.display().to_string(),
            });
        }
        if !map.name().is_empty()
            && !recorded_map.ends_with(map.name())
            && !map.name().ends_with(&recorded_map)
        {
            report.warnings.push(format!(
                "the recording is of map {recorded_map:?}, the map given is {:?}",
                map.name()
            ));
        }
        let (t0, t1) = (hero_path[0].0, hero_path[hero_path.len() - 1].0);
        let n_frames = ((t1 - t0) * opts.fps + 1e-9).floor() as u64 + 1;
        let path_pts: Vec<Vec3> = hero_path.iter().map(|(_, p)| *p).collect();
        let route: Vec<RoutePoint> = driven_route(map, &path_pts);
        report.route_points = route.len();

        let mut json_controls = None;
        report.control_source = "recorder".into();
        if let Some(json_path) = &opts.log_json {
            let jerr = |detail: String| ImportError::LogJson {
                file: json_path.display().to_string(),
                detail,
            };
            let text = std::fs::read_to_string(json_path)
                .map_err(|e| jerr(format!("cannot read: {e}")))?;
            let log: LogJson = serde_json::from_str(&text)
                .map_err(|e| jerr(format!("not a Leaderboard log.json: {e}")))?;
            let frames_at: Vec<Vec3> = (0..n_frames)
                .map(|k| position_at(&hero_path, t0 + k as f64 / opts.fps))
                .collect();
            let min_overlap = (log.records.len().min(frames_at.len()) / 2).max(1);
            let a = logjson::align(&log.records, &frames_at, min_overlap)
                .ok_or_else(|| jerr("no record has an ego transform to align by, or the records do not overlap the recording".into()))?;
            if a.median_error_m > 1.0 {
                report.warnings.push(format!(
                    "log.json aligned at offset {} with a median ego-pose error of {:.2} m: is it the log of this recording?",
                    a.offset, a.median_error_m
                ));
            }
            let controls = (0..n_frames as i64)
                .map(|k| {
                    let i = k - a.offset;
                    (0..log.records.len() as i64)
                        .contains(&i)
                        .then(|| log.records[i as usize].control.control())
                })
                .collect();
            json_controls = Some(controls);
            report.alignment = Some(a);
            report.control_source = "log.json".into();
        }

        let mut header = LogHeader::new(map.name().to_string(), "carla-recorder");
        if header.town.is_empty() {
            header.town = recorded_map.clone();
        }
        header.fps = opts.fps;
        header.agent = opts.agent.clone();
        header.route = route;
        let x = &mut header.extra;
        x.insert(
            "source_file".into(),
            path.file_name()
                .map(|f| f.to_string_lossy().into_owned())
                .unwrap_or_default()
                .into(),
        );
        x.insert("recorded_map".into(), recorded_map.into());
        x.insert("recording_date_unix_s".into(), date.into());
        x.insert("hero_id".into(), report.hero_id.into());
        x.insert("hero_type".into(), report.hero_type.clone().into());
        x.insert(
            "control_source".into(),
            report.control_source.clone().into(),
        );
        x.insert("route".into(), "driven path of the hero, 1 m apart".into());
        if let Some(a) = report.alignment {
            x.insert("log_json_offset_frames".into(), a.offset.into());
        }
        report.frames = n_frames;
        report.duration_s = (n_frames - 1) as f64 / opts.fps;
        Ok(CarlaImport {
            path,
            map,
            opts,
            header,
            json_controls,
            report,
        })
    }

    pub fn header(&self) -> &LogHeader {
        &self.header
    }

    /// Second pass: every 20 Hz frame, in order, to `on_frame`.
    pub fn run(
        mut self,
        mut on_frame: impl FnMut(DriveFrame) -> Result<(), DriveLogError>,
    ) -> Result<ImportReport, ImportError> {
        let err = recorder_err(&self.path);
        let mut reader = LogReader::open(&self.path).map_err(&err)?;
        let mut world = WorldState::new();
        let mut frame = Frame::default();
        let mut lights = LightMatcher::new(self.map);
        let mut tracker = RouteTracker::new();
        let mut prev: Option<KeyFrame> = None;
        let mut pending_events: Vec<Event> = Vec::new();
        let mut next_k: u64 = 0;
        let mut t0 = None;
        let mut blocked_s = 0.0;
        let dt_out = 1.0 / self.opts.fps;
        while next_k < self.report.frames && reader.read_frame(&mut frame).map_err(&err)? {
            world.apply(&frame);
            let cur = key_frame(
                &world,
                self.opts.keep_static_props,
                self.opts.use_recorded_velocities,
            );
            if cur.hero.is_none() {
                continue;
            }
            self.report.underground_max = self.report.underground_max.max(cur.underground);
            for other in &cur.hero_collisions {
                pending_events.push(Event {
                    kind: "collision".into(),
                    other_actor_id: *other,
                    detail: format!("CARLA frame {}", cur.carla_frame),
                });
            }
            let start = *t0.get_or_insert(cur.time_s);
            let a = prev.as_ref().unwrap_or(&cur);
            while next_k < self.report.frames {
                let t = start + next_k as f64 * dt_out;
                if t > cur.time_s + 1e-9 {
                    break;
                }
                let span = cur.time_s - a.time_s;
                let alpha = if span > 0.0 {
                    ((t - a.time_s) / span).clamp(0.0, 1.0)
                } else {
                    1.0
                };
                let f = self.make_frame(
                    a,
                    &cur,
                    alpha,
                    next_k,
                    t,
                    &mut lights,
                    &mut tracker,
                    &mut blocked_s,
                    &mut pending_events,
                );
                on_frame(f)?;
                next_k += 1;
            }
            prev = Some(cur);
        }
        if next_k < self.report.frames {
            self.report
                .warnings
                .push(format!("{} of {} frames made", next_k, self.report.frames));
            self.report.frames = next_k;
        }
        let (seen, matched, max_m) = lights.stats();
        self.report.lights_seen = seen;
        self.report.lights_matched = matched;
        self.report.lights_max_match_m = max_m;
        Ok(self.report)
    }

    #[allow(clippy::too_many_arguments)]
    fn make_frame(
        &mut self,
        a: &KeyFrame,
        b: &KeyFrame,
        alpha: f64,
        k: u64,
        t: f64,
        lights: &mut LightMatcher,
        tracker: &mut RouteTracker,
        blocked_s: &mut f64,
        events: &mut Vec<Event>,
    ) -> DriveFrame {
        let dt = b.time_s - a.time_s;
        let hb = b.hero.as_ref().expect("key frames with a hero only");
        let (ego, ego_derived) = resample::actor_at(a.hero.as_ref(), hb, alpha, dt);
        let (actors, derived) = resample::actors_at(a, b, alpha);
        self.report.derived_velocities += derived as u64 + ego_derived as u64;
        let near = if alpha < 0.5 { a } else { b };
        let el = ego.pose.location;
        let traffic_lights = near
            .lights
            .iter()
            .filter(|l| {
                (l.location.x - el.x).hypot(l.location.y - el.y) <= self.opts.light_radius_m
            })
            .map(|l| lights.snapshot(l))
            .collect();
        let route = &self.header.route;
        let i = tracker.update(route, el);
        let end = (i + ROUTE_AHEAD).min(route.len());
        let route_ahead = route[i.min(end)..end]
            .iter()
            .map(|p| p.location())
            .collect();
        let control = match &self.json_controls {
            Some(c) => c.get(k as usize).copied().flatten().unwrap_or_default(),
            None => near
                .control
                .map(|c| Control {
                    steer: c.steer,
                    throttle: c.throttle,
                    brake: c.brake,
                    hand_brake: c.hand_brake,
                    reverse: c.reverse,
                })
                .unwrap_or_default(),
        };
        let speed = ego.velocity.norm_2d();
        *blocked_s = if speed < 0.1 {
            *blocked_s + 1.0 / self.opts.fps
        } else {
            0.0
        };
        let wp = self
            .map
            .get_waypoint(Location::new(el.x, el.y, el.z), true, LaneType::DRIVING);
        let speed_limit_kmh = wp
            .and_then(|w| self.map.speed_limit_mps(&w))
            .map(|v| v * 3.6);
        let tgt = target(route, i, &ego.pose);
        let measurements = Measurements {
            speed_mps: speed,
            speed_limit_kmh,
            blocked_time_s: *blocked_s,
            target_point: tgt.map(|(p, _)| p),
            command: tgt.map(|(_, c)| c).unwrap_or(-1),
        };
        DriveFrame {
            snapshot: WorldSnapshot {
                frame: k,
                time_s: t,
                ego,
                actors,
                traffic_lights,
                stop_zone: None,
                route: route_ahead,
            },
            control,
            measurements,
            events: std::mem::take(events),
        }
    }
}

/// Imports a recording into a driving log file.
pub fn import_to_file(
    log: impl AsRef<Path>,
    map: &Map,
    opts: ImportOptions,
    out: impl AsRef<Path>,
) -> Result<ImportReport, ImportError> {
    let imp = CarlaImport::prepare(log, map, opts)?;
    let mut w = DriveLogWriter::create(out, imp.header())?;
    let report = imp.run(|f| w.write(&f))?;
    w.finish()?;
    Ok(report)
}
