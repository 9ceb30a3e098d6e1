//! One training sample: the BEV at the (shifted) ego pose, the measurement vector and the
//! targets, all in the shifted ego frame.

use crate::augment::{shift_snapshot, PoseShift};
use crate::index::{LogIndex, WAYPOINTS};
use crate::measurements::{normalize_speed, Measurements, MEASUREMENTS};
use priboot_bev::{BevConfig, BevRenderer, Preset, StaticLayers, LAYER_COUNT, NET};
use priboot_snapshot::WorldSnapshot;
use std::collections::HashMap;
use std::sync::Arc;

/// Which BEV the network gets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BevInput {
    /// 3×224×224 RGB, ImageNet-normalised (the original's input).
    Rgb,
    /// 14×224×224 layer masks (the "w/ masks" ablation): each layer's area coverage of the
    /// pixel, 1 inside a shape, 0 outside, a fraction on its edges (what an area resize of
    /// the 0/1 full-size masks gives).
    Masks,
}

impl BevInput {
    pub fn channels(self) -> usize {
        match self {
            BevInput::Rgb => 3,
            BevInput::Masks => LAYER_COUNT,
        }
    }
}

/// Which sample: a log of the dataset and a frame position in it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct SampleId {
    /// Index of the log in [`crate::Dataset::logs`].
    pub log: u32,
    /// Frame position in the log (from 0).
    pub frame: u32,
}

/// Measurements and targets of a sample (everything but the image).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Targets {
    pub measurements: Measurements,
    /// The demonstrator's positions 0.5, 1.0, 1.5, 2.0 s later, in the shifted ego frame
    /// (x forward, y right), metres.
    pub waypoints: [[f64; 2]; WAYPOINTS],
    /// Target speed, m/s: the demonstrator's speed at this frame (the auxiliary speed head
    /// reads it from the image, as TCP's does).
    pub speed_mps: f64,
}

impl Targets {
    /// Measurements and targets of frame `pos` of `log` seen from the ego moved by `shift`.
    /// `pos` must be one of `log.samples`.
    pub fn of(log: &LogIndex, pos: usize, shift: &PoseShift) -> Targets {
        let f = &log.frames[pos];
        let pose = shift.apply(&f.pose);
        let waypoints = std::array::from_fn(|k| {
            let l = &log.frames[pos + (k + 1) * log.step].pose.location;
            let (x, y) = pose.to_local_2d(l.x, l.y);
            [x, y]
        });
        let tp = f.target_point.unwrap_or([0.0, 0.0]);
        let target_point_m = if shift.is_none() {
            tp
        } else {
            // The logged point is fixed in the world: back to the world from the logged
            // pose, then into the shifted one.
            let (wx, wy) = f.pose.to_world_2d(tp[0], tp[1]);
            let (x, y) = pose.to_local_2d(wx, wy);
            [x, y]
        };
        Targets {
            measurements: Measurements {
                speed_mps: f.speed_mps,
                speed_limit_kmh: f.speed_limit_kmh.unwrap_or(0.0),
                block_time_s: f.blocked_time_s,
                target_point_m,
                command: f.command,
            },
            waypoints,
            speed_mps: f.speed_mps,
        }
    }

    /// Writes the network's vectors: measurements (11), waypoints (4×2), speed (1).
    pub fn write(&self, meas: &mut [f32], wps: &mut [f32], speed: &mut f32) {
        meas.copy_from_slice(&self.measurements.to_vector());
        for (k, w) in self.waypoints.iter().enumerate() {
            wps[2 * k] = w[0] as f32;
            wps[2 * k + 1] = w[1] as f32;
        }
        *speed = normalize_speed(self.speed_mps);
    }
}

/// A whole sample, as [`crate::Loader::sample`] gives it.
#[derive(Debug, Clone)]
pub struct Sample {
    pub id: SampleId,
    pub shift: PoseShift,
    /// [channels, 224, 224].
    pub image: Vec<f32>,
    pub measurements: [f32; MEASUREMENTS],
    /// [4, 2].
    pub waypoints: [f32; 2 * WAYPOINTS],
    pub speed: f32,
    pub targets: Targets,
    /// The snapshot the image was drawn from (ego and route moved by the shift).
    pub snapshot: WorldSnapshot,
}

/// Renderers for every town of a dataset (one per town, built from shared static layers),
/// and the per-sample drawing. One per thread.
pub struct SampleRenderer {
    statics: Arc<HashMap<String, Arc<StaticLayers>>>,
    preset: Preset,
    renderers: HashMap<String, BevRenderer>,
}

impl SampleRenderer {
    pub fn new(statics: Arc<HashMap<String, Arc<StaticLayers>>>, preset: Preset) -> Self {
        SampleRenderer {
            statics,
            preset,
            renderers: HashMap::new(),
        }
    }

    /// The renderer of `town` (its static layers must have been built).
    pub fn renderer(&mut self, town: &str) -> Option<&mut BevRenderer> {
        if !self.renderers.contains_key(town) {
            let st = self.statics.get(town)?;
            self.renderers.insert(
                town.to_string(),
                BevRenderer::with_static_layers(Arc::clone(st), BevConfig::new(self.preset)),
            );
        }
        self.renderers.get_mut(town)
    }

    /// Draws `snap` as the network input into `out` ([channels, 224, 224]), a slot of a
    /// batch: RGB with streaming stores (`render_network_input_streamed_into`), masks in
    /// place.
    pub fn draw(&mut self, town: &str, snap: &WorldSnapshot, input: BevInput, out: &mut [f32]) {
        let r = self
            .renderer(town)
            .expect("the loader builds every town's layers before drawing");
        match input {
            BevInput::Rgb => r.render_network_input_streamed_into(snap, out),
            BevInput::Masks => r.render_mask_tensor_into(snap, out),
        }
    }
}

/// Builds the sample of frame `pos` of `log` from its decoded snapshot.
pub fn build_sample(
    renderer: &mut SampleRenderer,
    log: &LogIndex,
    id: SampleId,
    mut snap: WorldSnapshot,
    shift: PoseShift,
    input: BevInput,
) -> Sample {
    let pos = id.frame as usize;
    shift_snapshot(&mut snap, log, pos, &shift);
    let mut image = vec![0f32; input.channels() * NET * NET];
    renderer.draw(&log.header.town, &snap, input, &mut image);
    let targets = Targets::of(log, pos, &shift);
    let mut measurements = [0f32; MEASUREMENTS];
    let mut waypoints = [0f32; 2 * WAYPOINTS];
    let mut speed = 0f32;
    targets.write(&mut measurements, &mut waypoints, &mut speed);
    Sample {
        id,
        shift,
        image,
        measurements,
        waypoints,
        speed,
        targets,
        snapshot: snap,
    }
}
