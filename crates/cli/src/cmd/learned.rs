//! The trained network as the PRIBOOT agent's [`WaypointPolicy`] (torch builds only).
//!
//! It lives in the CLI because it is the one place that sees both `priboot-model`
//! (libtorch) and `priboot-agents` (torch-free), and every user of it (train's sanity
//! check, eval, experiment, demo) is a CLI command; a separate crate would add a manifest
//! and a CI exclusion for a hundred lines.
//!
//! Eval / experiment (issue #8 part 3) build the agent from it:
//! `PribootAgent::new(TorchPolicy::load(checkpoint, device)?)`.
use anyhow::{bail, Context};
use priboot_agents::priboot::policy::NUM_WAYPOINTS;
use priboot_agents::priboot::{PolicyError, PolicyOutput, WaypointPolicy};
use priboot_bev::{
    area_resize, normalize_crop, RgbImage, IMAGENET_MEAN, IMAGENET_STD, NET, RESIZED,
};
use priboot_model::tch::{Device, Tensor};
use priboot_model::Model;
use std::path::Path;

/// A checkpoint driving: BEV RGB → network input (the original's area resize to 256,
/// centre crop 224, ImageNet normalisation) → waypoints.
pub struct TorchPolicy {
    model: Model,
    input: Vec<f32>,
}

impl TorchPolicy {
    /// Opens a checkpoint (directory or its `.safetensors`) on `device`.
    pub fn load(checkpoint: &Path, device: Device) -> anyhow::Result<TorchPolicy> {
        let model = Model::load(checkpoint, device)
            .with_context(|| format!("loading {}", checkpoint.display()))?;
        let c = model.config();
        if c.num_waypoints != NUM_WAYPOINTS as i64 || c.measurements != 11 {
            bail!(
                "{}: the agent drives 4 waypoints from 11 measurements; this checkpoint has {} and {}",
                checkpoint.display(),
                c.num_waypoints,
                c.measurements
            );
        }
        if c.in_channels != 3 || c.crop_size != NET as i64 {
            bail!(
                "{}: the agent feeds {NET}×{NET} RGB; this checkpoint takes {} channels at {} px",
                checkpoint.display(),
                c.in_channels,
                c.crop_size
            );
        }
        Ok(TorchPolicy {
            model,
            input: vec![0.0; 3 * NET * NET],
        })
    }

    /// Fills `self.input` from a 1000×800 BEV, a 256×256 resize, or a 224×224 network view.
    fn prepare(&mut self, bev: &RgbImage) -> Result<(), PolicyError> {
        match (bev.width, bev.height) {
            (NET, NET) => {
                let n = NET * NET;
                for (i, px) in bev.data.chunks_exact(3).enumerate() {
                    for ch in 0..3 {
                        self.input[ch * n + i] =
                            (px[ch] as f32 / 255.0 - IMAGENET_MEAN[ch]) / IMAGENET_STD[ch];
                    }
                }
            }
            (RESIZED, RESIZED) => normalize_crop(bev, &mut self.input),
            (w, h) if w >= RESIZED && h >= RESIZED => {
                normalize_crop(&area_resize(bev, RESIZED, RESIZED), &mut self.input)
            }
            (w, h) => {
                return Err(PolicyError(format!(
                    "BEV is {w}×{h}; expected 800×1000, 256×256 or 224×224"
                )))
            }
        }
        Ok(())
    }
}

impl WaypointPolicy for TorchPolicy {
    fn predict(
        &mut self,
        bev: &RgbImage,
        measurements: &[f32; 11],
    ) -> Result<PolicyOutput, PolicyError> {
        self.prepare(bev)?;
        let device = self.model.device();
        let image = Tensor::from_slice(&self.input)
            .view([1, 3, NET as i64, NET as i64])
            .to_device(device);
        let vm = Tensor::from_slice(measurements)
            .view([1, 11])
            .to_device(device);
        let p = self
            .model
            .predict(&image, &vm)
            .map_err(|e| PolicyError(e.to_string()))?;
        let wp: Vec<f32> = Vec::<f32>::try_from(p.waypoints.to_device(Device::Cpu).flatten(0, -1))
            .map_err(|e| PolicyError(e.to_string()))?;
        let speed = p.speed.to_device(Device::Cpu).double_value(&[0, 0]) as f32;
        let mut waypoints = [[0f32; 2]; NUM_WAYPOINTS];
        for (i, w) in waypoints.iter_mut().enumerate() {
            *w = [wp[2 * i], wp[2 * i + 1]];
        }
        Ok(PolicyOutput { waypoints, speed })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use priboot_agents::priboot::{PribootAgent, StepInputs};
    use priboot_model::{BackboneKind, ModelConfig};
    use priboot_snapshot::{ActorClass, ActorState, Pose, Vec3, WorldSnapshot};

    #[test]
    fn a_checkpoint_drives_the_agent() {
        priboot_model::set_threads(2);
        let dir = std::env::temp_dir().join(format!("priboot-learned-{}", std::process::id()));
        let cfg = ModelConfig::with_backbone(BackboneKind::EfficientnetLite0);
        priboot_model::tch::manual_seed(0);
        Model::new(&cfg, Device::Cpu).unwrap().save(&dir).unwrap();
        let policy = TorchPolicy::load(&dir, Device::Cpu).unwrap();
        let mut agent = PribootAgent::new(policy);
        let bev = RgbImage::new(800, 1000);
        let snap = WorldSnapshot {
            frame: 0,
            time_s: 0.0,
            ego: ActorState {
                id: 1,
                class: ActorClass::Vehicle,
                type_id: "vehicle.lincoln.mkz_2020".into(),
                pose: Pose::flat(0.0, 0.0, 0.0),
                extent: Vec3::new(2.45, 1.06, 0.76),
                velocity: Vec3::default(),
            },
            actors: vec![],
            traffic_lights: vec![],
            stop_zone: None,
            route: vec![],
        };
        let input = StepInputs {
            speed_mps: 0.0,
            measurements: [0.0; 11],
            bev: Some(&bev),
            snapshot: &snap,
            light: None,
        };
        agent.step_with(&input);
        assert!(agent.policy_error().is_none(), "{:?}", agent.policy_error());
        let d = agent.last_debug().unwrap();
        assert!(d.network_waypoints.iter().flatten().all(|v| v.is_finite()));
        // A BEV of another size is refused, not silently resized.
        let mut p = TorchPolicy::load(&dir, Device::Cpu).unwrap();
        assert!(p.prepare(&RgbImage::new(100, 100)).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
