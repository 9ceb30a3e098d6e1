//! The network behind the agent, as a trait: BEV + measurement vector in, four ego-frame
//! waypoints (0.5 s apart) and the speed head out. The libtorch model implements it outside
//! this crate; the two policies here are torch-free stand-ins for tests and smoke runs.

use priboot_bev::RgbImage;

/// Number of predicted waypoints.
pub const NUM_WAYPOINTS: usize = 4;

/// What the policy predicts for one tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PolicyOutput {
    /// Ego frame (x forward, y right), metres, cumulative from the ego.
    pub waypoints: [[f32; 2]; NUM_WAYPOINTS],
    /// The speed head (normalised like the measurement vector's speed; unused for control).
    pub speed: f32,
}

/// A policy failure (the agent brakes and keeps the message).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("policy: {0}")]
pub struct PolicyError(pub String);

/// Which BEV input a policy reads; the agent asks the runner for that view.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PolicyInput {
    /// The RGB BEV (the 224×224 network view).
    #[default]
    Rgb,
    /// The 14 layer masks at 224×224 (networks trained on masks: the "w/ masks" ablation).
    Masks,
}

/// The BEV a policy is given: what the observation carried.
#[derive(Clone, Copy, Debug, Default)]
pub struct BevInput<'a> {
    /// The RGB BEV: the 224×224 network view (a policy may also accept the 1000×800 frame,
    /// ego at row 700, col 400).
    pub rgb: Option<&'a RgbImage>,
    /// The mask tensor, CHW f32 14×224×224, coverage in [0, 1] (`sim::Observation::masks`).
    pub masks: Option<&'a [f32]>,
}

/// The network: `bev` the view the runner rendered for the agent (see [`PolicyInput`]);
/// `measurements` the 11-value vector of [`super::measurement_vector`].
pub trait WaypointPolicy: Send {
    /// The BEV input this policy reads.
    fn input(&self) -> PolicyInput {
        PolicyInput::Rgb
    }
    fn predict(
        &mut self,
        bev: &BevInput<'_>,
        measurements: &[f32; 11],
    ) -> Result<PolicyOutput, PolicyError>;
}

/// Always the same prediction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstantPolicy(pub PolicyOutput);

impl ConstantPolicy {
    /// Straight ahead at `speed_mps` (points `speed_mps / 2` metres apart).
    pub fn straight(speed_mps: f32) -> ConstantPolicy {
        let gap = speed_mps / 2.0;
        let mut w = [[0.0; 2]; NUM_WAYPOINTS];
        for (i, p) in w.iter_mut().enumerate() {
            p[0] = gap * (i + 1) as f32;
        }
        ConstantPolicy(PolicyOutput {
            waypoints: w,
            speed: 0.0,
        })
    }
}

impl WaypointPolicy for ConstantPolicy {
    fn predict(
        &mut self,
        _bev: &BevInput<'_>,
        _m: &[f32; 11],
    ) -> Result<PolicyOutput, PolicyError> {
        Ok(self.0)
    }
}

/// A blind stand-in for the network: waypoints on the straight line towards the target
/// point (measurements 3, 4) at `speed_mps`. It ignores the BEV, so it neither stops for
/// anything nor follows curves well; the agent's heuristics still apply.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TargetPointPolicy {
    pub speed_mps: f32,
}

impl WaypointPolicy for TargetPointPolicy {
    fn predict(&mut self, _bev: &BevInput<'_>, m: &[f32; 11]) -> Result<PolicyOutput, PolicyError> {
        let (x, y) = (m[3], m[4]);
        let n = x.hypot(y);
        let (ux, uy) = if n > 1e-3 { (x / n, y / n) } else { (1.0, 0.0) };
        let gap = (self.speed_mps / 2.0).min(n / NUM_WAYPOINTS as f32);
        let mut w = [[0.0; 2]; NUM_WAYPOINTS];
        for (i, p) in w.iter_mut().enumerate() {
            let d = gap * (i + 1) as f32;
            *p = [ux * d, uy * d];
        }
        Ok(PolicyOutput {
            waypoints: w,
            speed: 0.0,
        })
    }
}
