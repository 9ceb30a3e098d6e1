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
use priboot_agents::priboot::{BevInput, PolicyError, PolicyInput, PolicyOutput, WaypointPolicy};
use priboot_bev::{
    area_resize, normalize_crop, IMAGENET_MEAN, IMAGENET_STD, LAYER_COUNT, NET, RESIZED,
};
use priboot_model::tch::Device;
use priboot_model::{Inference, Layout, Model};
use std::path::Path;

/// A checkpoint driving. RGB checkpoints: BEV RGB → network input (the original's area
/// resize to 256, centre crop 224, ImageNet normalisation); 14-channel checkpoints: the
/// 14×224×224 mask tensor as it comes (coverage in [0, 1], as the dataset trains on).
/// The forward runs on [`Inference`]: BatchNorm folded, no autograd, channels-last, the
/// input written straight into its reused tensor.
pub struct TorchPolicy {
    inference: Inference,
    input: PolicyInput,
}

impl TorchPolicy {
    /// Opens a checkpoint (directory or its `.safetensors`) on `device`.
    pub fn load(checkpoint: &Path, device: Device) -> anyhow::Result<TorchPolicy> {
        Self::load_with(checkpoint, device, Layout::ChannelsLast)
    }

    /// As [`Self::load`], with the activation layout of the forward pass chosen (the
    /// agent-step benchmark compares them).
    pub fn load_with(
        checkpoint: &Path,
        device: Device,
        layout: Layout,
    ) -> anyhow::Result<TorchPolicy> {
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
        let input = match c.in_channels {
            3 => PolicyInput::Rgb,
            n if n == LAYER_COUNT as i64 => PolicyInput::Masks,
            n => bail!(
                "{}: the agent feeds RGB (3 channels) or the {LAYER_COUNT} BEV masks; this checkpoint takes {n} channels",
                checkpoint.display()
            ),
        };
        if c.crop_size != NET as i64 {
            bail!(
                "{}: the agent feeds {NET}×{NET} views; this checkpoint takes {} px",
                checkpoint.display(),
                c.crop_size
            );
        }
        Ok(TorchPolicy {
            inference: Inference::new(model, layout),
            input,
        })
    }

    /// Writes the network input for `bev` into the inference buffer: RGB from a 1000×800
    /// BEV, a 256×256 resize or the 224×224 network view; or the masks as given.
    fn prepare(&mut self, bev: &BevInput<'_>) -> Result<(), PolicyError> {
        let out = self.inference.image_input();
        if self.input == PolicyInput::Masks {
            let m = bev.masks.ok_or_else(|| {
                PolicyError("this checkpoint reads the BEV masks; none given".into())
            })?;
            if m.len() != out.len() {
                return Err(PolicyError(format!(
                    "BEV masks hold {} values; expected {LAYER_COUNT}×{NET}×{NET}",
                    m.len()
                )));
            }
            out.copy_from_slice(m);
            return Ok(());
        }
        let rgb = bev
            .rgb
            .ok_or_else(|| PolicyError("this checkpoint reads the RGB BEV; none given".into()))?;
        match (rgb.width, rgb.height) {
            (NET, NET) => {
                let n = NET * NET;
                let scale: [f32; 3] = std::array::from_fn(|c| 1.0 / (255.0 * IMAGENET_STD[c]));
                let offset: [f32; 3] = std::array::from_fn(|c| -IMAGENET_MEAN[c] / IMAGENET_STD[c]);
                let (r, rest) = out.split_at_mut(n);
                let (g, b) = rest.split_at_mut(n);
                for (i, px) in rgb.data.chunks_exact(3).enumerate() {
                    r[i] = px[0] as f32 * scale[0] + offset[0];
                    g[i] = px[1] as f32 * scale[1] + offset[1];
                    b[i] = px[2] as f32 * scale[2] + offset[2];
                }
            }
            (RESIZED, RESIZED) => normalize_crop(rgb, out),
            (w, h) if w >= RESIZED && h >= RESIZED => {
                normalize_crop(&area_resize(rgb, RESIZED, RESIZED), out)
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
    fn input(&self) -> PolicyInput {
        self.input
    }

    fn predict(
        &mut self,
        bev: &BevInput<'_>,
        measurements: &[f32; 11],
    ) -> Result<PolicyOutput, PolicyError> {
        self.prepare(bev)?;
        self.inference
            .measurements_input()
            .copy_from_slice(measurements);
        let out = self
            .inference
            .run()
            .map_err(|e| PolicyError(e.to_string()))?;
        let mut waypoints = [[0f32; 2]; NUM_WAYPOINTS];
        for (w, p) in waypoints.iter_mut().zip(&out.waypoints) {
            *w = *p;
        }
        Ok(PolicyOutput {
            waypoints,
            speed: out.speed,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use priboot_agents::priboot::{PribootAgent, Rule, StepInputs};
    use priboot_bev::RgbImage;
    use priboot_model::{BackboneKind, ModelConfig};
    use priboot_routes::{read_route_file, RoutePlanner};
    use priboot_sim::{run_route, Agent, BevView, MapContext, RunConfig, WorldConfig};
    use priboot_snapshot::{ActorClass, ActorState, Pose, Vec3, WorldSnapshot};
    use std::sync::Arc;

    const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data");

    /// An untrained checkpoint of `cfg` in a fresh temp dir.
    fn checkpoint(name: &str, cfg: &ModelConfig) -> std::path::PathBuf {
        let dir =
            std::env::temp_dir().join(format!("priboot-learned-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        priboot_model::tch::manual_seed(0);
        Model::new(cfg, Device::Cpu).unwrap().save(&dir).unwrap();
        dir
    }

    #[test]
    fn a_checkpoint_drives_the_agent() {
        priboot_model::set_threads(2);
        let cfg = ModelConfig::with_backbone(BackboneKind::EfficientnetLite0);
        let dir = checkpoint("rgb", &cfg);
        let policy = TorchPolicy::load(&dir, Device::Cpu).unwrap();
        let mut agent = PribootAgent::new(policy);
        assert_eq!(agent.bev_view(), BevView::NetworkRgb);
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
            masks: None,
            snapshot: &snap,
            light: None,
        };
        agent.step_with(&input);
        assert!(agent.policy_error().is_none(), "{:?}", agent.policy_error());
        let d = agent.last_debug().unwrap();
        assert!(d.network_waypoints.iter().flatten().all(|v| v.is_finite()));
        // The reused buffers give the same answer for the same input (CHW order kept).
        let first = d.network_waypoints;
        agent.step_with(&input);
        assert_eq!(agent.last_debug().unwrap().network_waypoints, first);
        // A BEV of another size is refused, not silently resized; an RGB checkpoint given
        // only masks is refused too.
        let mut p = TorchPolicy::load(&dir, Device::Cpu).unwrap();
        let small = RgbImage::new(100, 100);
        let rgb = |img| BevInput {
            rgb: Some(img),
            masks: None,
        };
        assert!(p.prepare(&rgb(&small)).is_err());
        let masks = vec![0f32; LAYER_COUNT * NET * NET];
        let only_masks = BevInput {
            rgb: None,
            masks: Some(&masks),
        };
        assert!(p.prepare(&only_masks).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// The "w/ masks" ablation: an untrained 14-channel checkpoint asks for the mask view,
    /// gets the masks through the observation and drives a few seconds in closed loop.
    #[test]
    fn a_masks_checkpoint_drives_in_closed_loop() {
        priboot_model::set_threads(2);
        let cfg = ModelConfig {
            in_channels: LAYER_COUNT as i64,
            ..ModelConfig::with_backbone(BackboneKind::EfficientnetLite0)
        };
        let dir = checkpoint("masks", &cfg);
        let policy = TorchPolicy::load(&dir, Device::Cpu).unwrap();
        assert_eq!(policy.input(), PolicyInput::Masks);
        let mut agent = PribootAgent::new(policy);
        assert!(agent.wants_bev());
        assert_eq!(agent.bev_view(), BevView::NetworkMasks);

        let file = read_route_file(Path::new(&format!("{DATA}/routes/bench2drive220.xml")))
            .expect("route file");
        let route = file
            .routes
            .iter()
            .find(|r| r.town == "Town01")
            .expect("a Town01 route");
        let map = priboot_map::Map::from_file(format!("{DATA}/maps/Town01.xodr")).expect("map");
        let ctx = Arc::new(MapContext::new(Arc::new(map)));
        let dense = RoutePlanner::new(&*ctx.map)
            .plan(&route.keypoints)
            .expect("plan");
        let cfg = RunConfig {
            world: WorldConfig {
                vehicles: 0,
                walkers: 0,
                props: 0,
                ..WorldConfig::default()
            },
            // 3 s at 20 Hz (debug build: the masks are drawn every tick).
            max_ticks: 60,
            ..RunConfig::default()
        };
        let run =
            run_route(&ctx, &dense, "RouteScenario_0_rep0", 0, &mut agent, &cfg).expect("run");
        assert_eq!(run.ticks, 60);
        // Every tick reached the network: no "no masks" policy error, finite waypoints.
        assert!(agent.policy_error().is_none(), "{:?}", agent.policy_error());
        let log = agent.debug_log();
        assert_eq!(log.len(), 60);
        assert!(log.iter().all(|r| r.rule != Rule::PolicyError));
        assert!(log
            .iter()
            .all(|r| r.network_waypoints.iter().flatten().all(|v| v.is_finite())));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
