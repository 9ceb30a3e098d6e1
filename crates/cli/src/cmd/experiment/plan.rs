//! What `priboot experiment paper` runs at each scale: towns per split, route counts and
//! lengths, traffic, and the training recipe. One place, so the report can print it.

use clap::ValueEnum;

/// `small`'s backbone freeze with ImageNet weights: stem + MBConv stages 1–6, the prefix
/// the training cache holds (measured in docs/experiment.md).
const SMALL_FREEZE: i64 = 7;
/// `small`'s training cache for the pretrained variants: this many augmented samples have
/// their frozen prefix run once, then every epoch is a pass over them (session 6: the cached
/// hour reached a validation loss 26 % below the uncached one's, docs/experiment.md).
const SMALL_CACHED_PREFIX_SAMPLES: usize = 10240;
/// `small`'s epoch length in samples for the network trained from scratch (nothing frozen,
/// so nothing to cache; several validation points in the hour).
const SMALL_SAMPLES_PER_EPOCH: usize = 2048;
/// `small` validates on every k-th batch of the held-out training route.
const SMALL_VAL_BATCH_STRIDE: usize = 8;

/// The sizes of the experiment.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Scale {
    /// Two CPU cores, under an hour (training three networks included): short routes, Lite0
    /// with stages 0–6 frozen and cached, 5 epochs over 10,240 samples (w/ masks, from
    /// scratch: one epoch of 2,048).
    Small,
    /// One GPU, sized like the paper: 20 long training routes (~700k frames), validation
    /// routes 0–9 in the held-out towns, B0, the original recipe.
    Full,
    /// A smoke test of the pipeline (generated towns only, one short route per split, light
    /// traffic); the test suite runs it.
    Tiny,
}

impl Scale {
    pub fn name(self) -> &'static str {
        match self {
            Scale::Small => "small",
            Scale::Full => "full",
            Scale::Tiny => "tiny",
        }
    }
}

/// A town of the experiment: a CARLA map read from the maps folder, or a generated one.
#[derive(Clone, Debug, PartialEq)]
pub struct Town {
    pub name: String,
    /// `Some((size, seed))`: made with `priboot map generate`.
    pub generated: Option<(String, u64)>,
}

impl Town {
    fn carla(name: &str) -> Town {
        Town {
            name: name.into(),
            generated: None,
        }
    }
    fn generated(name: &str, size: &str, seed: u64) -> Town {
        Town {
            name: name.into(),
            generated: Some((size.into(), seed)),
        }
    }
}

/// Routes of one split in every town of it.
#[derive(Clone, Debug, PartialEq)]
pub struct RouteSpec {
    pub per_town: usize,
    pub length: String,
    /// Place LB2.0 scenario instances along the routes (`routes generate --scenarios`).
    pub scenarios: bool,
}

/// One trained network.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Variant {
    /// Folder and label: `priboot`, `wo_aug`, `w_masks`.
    pub id: &'static str,
    /// The paper's name.
    pub label: &'static str,
    pub augment: bool,
    /// The 14-channel mask input instead of the RGB BEV.
    pub masks: bool,
    /// Start from the ImageNet backbone weights when given (the masks variant never does:
    /// its first convolution is widened, the paper trains it from scratch).
    pub pretrained: bool,
}

pub const VARIANTS: [Variant; 3] = [
    Variant {
        id: "priboot",
        label: "PRIBOOT",
        augment: true,
        masks: false,
        pretrained: true,
    },
    Variant {
        id: "wo_aug",
        label: "PRIBOOT w/o aug",
        augment: false,
        masks: false,
        pretrained: true,
    },
    Variant {
        id: "w_masks",
        label: "PRIBOOT w/ masks",
        augment: true,
        masks: true,
        pretrained: false,
    },
];

/// The training recipe handed to `priboot train` (its config JSON; the rest of the
/// original recipe stays at the model crate's defaults).
#[derive(Clone, Debug, PartialEq)]
pub struct Training {
    /// `efficientnet_lite0` or `efficientnet_b0`.
    pub backbone: &'static str,
    pub epochs: u64,
    /// Epochs of a network that starts from scratch (nothing to freeze: every stage trains,
    /// a slower step on the CPU).
    pub epochs_from_scratch: u64,
    pub batch_size: usize,
    /// Gradient accumulation: micro-batches of this size (0: none).
    pub micro_batch: usize,
    pub patience: u64,
    /// Fraction of the training logs (by route) kept for the validation loss.
    pub val_fraction: f64,
    pub device: &'static str,
    /// Backbone stages kept frozen at their ImageNet weights (`freeze_backbone_stages`), for
    /// the variants that start from them; 0: all trained (the original recipe).
    pub freeze_backbone_stages: i64,
    /// Training samples per epoch (`samples_per_epoch`; 0: every sample). Not given to the
    /// cached variants, whose epoch is one pass over the cache.
    pub samples_per_epoch: usize,
    /// Frozen-prefix training cache (`cached_prefix_samples`) of the variants that freeze
    /// pretrained stages; 0: none (the original recipe).
    pub cached_prefix_samples: usize,
    /// Validate on every k-th validation batch (`val_batch_stride`; 1: all).
    pub val_batch_stride: usize,
}

/// Everything one scale runs.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    pub scale: Scale,
    pub train_towns: Vec<Town>,
    pub val_towns: Vec<Town>,
    pub train_routes: RouteSpec,
    pub val_routes: RouteSpec,
    pub vehicles: usize,
    pub walkers: usize,
    /// Baselines evaluated beside the networks.
    pub baselines: Vec<&'static str>,
    pub training: Training,
    /// Frames of a validation log timed for the run-time table.
    pub timing_frames: usize,
}

impl Plan {
    pub fn new(scale: Scale) -> Plan {
        // The paper's split: training towns and a generated one, held-out towns to validate.
        let train_towns = vec![
            Town::carla("Town01"),
            Town::carla("Town02"),
            Town::carla("Town04"),
            Town::carla("Town06"),
            Town::generated("Gen01", "2km", 1),
        ];
        let val_towns = vec![Town::carla("Town07"), Town::carla("Town10HD")];
        let baselines = vec!["autopilot", "expert"];
        let world = priboot_sim::WorldConfig::default();
        match scale {
            // Sizing (docs/experiment.md): measured under load here, a Lite0 step costs
            // ~0.12 s a sample with the ImageNet stages up to 5 frozen (0.30 s from scratch)
            // and the closed-loop network ~50 ms a tick, so the networks see ~8k samples of
            // ~5 km of expert driving and the validation routes are short.
            Scale::Small => Plan {
                scale,
                train_towns,
                val_towns,
                // Two 500 m routes a town (~20k frames): an epoch is a shuffled slice of
                // `samples_per_epoch`, so more driving costs collection seconds, not training.
                train_routes: RouteSpec {
                    per_town: 2,
                    length: "500m".into(),
                    scenarios: true,
                },
                val_routes: RouteSpec {
                    per_town: 1,
                    length: "600m".into(),
                    scenarios: true,
                },
                vehicles: 30,
                walkers: 20,
                baselines,
                training: Training {
                    backbone: "efficientnet_lite0",
                    // 5 passes over 10,240 cached samples with stages 0–6 frozen (the
                    // cache fills at ~45 samples/s, an epoch runs at ~150: ~9 min a
                    // network, about what 4 × 2,048 uncached samples with stages 0–5
                    // frozen took); from scratch (w/ masks, ~3.3 samples/s) one epoch of
                    // 2,048 (docs/experiment.md).
                    epochs: 5,
                    epochs_from_scratch: 1,
                    batch_size: 32,
                    micro_batch: 0,
                    patience: 30,
                    val_fraction: 0.2,
                    device: "cpu",
                    freeze_backbone_stages: SMALL_FREEZE,
                    samples_per_epoch: SMALL_SAMPLES_PER_EPOCH,
                    cached_prefix_samples: SMALL_CACHED_PREFIX_SAMPLES,
                    val_batch_stride: SMALL_VAL_BATCH_STRIDE,
                },
                timing_frames: 200,
            },
            // 20 routes of ~7 km at 20 Hz is ~700k frames (a route of 29 min of driving);
            // validation routes 0-9: five per held-out town.
            Scale::Full => Plan {
                scale,
                train_towns,
                val_towns,
                train_routes: RouteSpec {
                    per_town: 4,
                    length: "7km".into(),
                    scenarios: true,
                },
                val_routes: RouteSpec {
                    per_town: 5,
                    length: "2km".into(),
                    scenarios: true,
                },
                vehicles: world.vehicles,
                walkers: world.walkers,
                baselines,
                training: Training {
                    backbone: "efficientnet_b0",
                    epochs: 200,
                    epochs_from_scratch: 200,
                    batch_size: 256,
                    micro_batch: 64,
                    patience: 30,
                    val_fraction: 0.1,
                    device: "cuda",
                    freeze_backbone_stages: 0,
                    samples_per_epoch: 0,
                    cached_prefix_samples: 0,
                    val_batch_stride: 1,
                },
                timing_frames: 1000,
            },
            Scale::Tiny => Plan {
                scale,
                train_towns: vec![Town::generated("GenTrain", "500m", 11)],
                val_towns: vec![Town::generated("GenVal", "500m", 12)],
                // Two, so the training split has a route for the validation loss.
                train_routes: RouteSpec {
                    per_town: 2,
                    length: "150m".into(),
                    scenarios: false,
                },
                val_routes: RouteSpec {
                    per_town: 1,
                    length: "150m".into(),
                    scenarios: false,
                },
                vehicles: 5,
                walkers: 2,
                baselines: vec!["autopilot", "expert", "standstill"],
                training: Training {
                    backbone: "efficientnet_lite0",
                    epochs: 1,
                    epochs_from_scratch: 1,
                    batch_size: 8,
                    micro_batch: 0,
                    patience: 30,
                    val_fraction: 0.5,
                    device: "cpu",
                    freeze_backbone_stages: 0,
                    samples_per_epoch: 0,
                    cached_prefix_samples: 0,
                    val_batch_stride: 1,
                },
                timing_frames: 20,
            },
        }
    }

    /// The training config JSON of a variant (`TrainRunConfig`; missing fields keep the
    /// original recipe's defaults).
    pub fn train_config(
        &self,
        v: &Variant,
        backbone_weights: Option<&std::path::Path>,
    ) -> serde_json::Value {
        let t = &self.training;
        let pretrained = v.pretrained && backbone_weights.is_some();
        let mut cfg = serde_json::json!({
            "model": {
                "backbone": t.backbone,
                "in_channels": if v.masks { 14 } else { 3 },
            },
            "epochs": if pretrained { t.epochs } else { t.epochs_from_scratch },
            "batch_size": t.batch_size,
            "micro_batch": t.micro_batch,
            "patience": t.patience,
        });
        if t.val_batch_stride > 1 {
            cfg["val_batch_stride"] = serde_json::json!(t.val_batch_stride);
        }
        // Only pretrained stages are worth freezing, and only a frozen prefix can be cached;
        // from scratch everything trains.
        let cached = pretrained && t.freeze_backbone_stages > 0 && t.cached_prefix_samples > 0;
        if t.samples_per_epoch > 0 && !cached {
            cfg["samples_per_epoch"] = serde_json::json!(t.samples_per_epoch);
        }
        if let (true, Some(w)) = (v.pretrained, backbone_weights) {
            cfg["backbone_weights"] = serde_json::json!(w);
            if t.freeze_backbone_stages > 0 {
                cfg["model"]["freeze_backbone_stages"] =
                    serde_json::json!(t.freeze_backbone_stages);
            }
        }
        if cached {
            cfg["cached_prefix_samples"] = serde_json::json!(t.cached_prefix_samples);
        }
        cfg
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splits_are_disjoint_and_full_is_paper_sized() {
        for scale in [Scale::Small, Scale::Full, Scale::Tiny] {
            let p = Plan::new(scale);
            for t in &p.val_towns {
                assert!(!p.train_towns.iter().any(|u| u.name == t.name), "{scale:?}");
            }
        }
        let full = Plan::new(Scale::Full);
        assert_eq!(full.train_towns.len() * full.train_routes.per_town, 20);
        assert_eq!(full.val_towns.len() * full.val_routes.per_town, 10);
        let names: Vec<&str> = full.val_towns.iter().map(|t| t.name.as_str()).collect();
        assert_eq!(names, ["Town07", "Town10HD"]);
    }

    #[test]
    fn masks_variant_is_14_channels_from_scratch() {
        let p = Plan::new(Scale::Small);
        let w = std::path::Path::new("lite0.pth");
        let [pri, no_aug, masks] = VARIANTS;
        assert_eq!(
            p.train_config(&pri, Some(w))["backbone_weights"],
            "lite0.pth"
        );
        assert_eq!(p.train_config(&pri, Some(w))["model"]["in_channels"], 3);
        assert!(!no_aug.augment && pri.augment);
        let m = p.train_config(&masks, Some(w));
        assert_eq!(m["model"]["in_channels"], 14);
        assert!(m.get("backbone_weights").is_none());
        assert!(p.train_config(&pri, None).get("backbone_weights").is_none());
        // small freezes the pretrained stages only; full keeps the original recipe.
        let frozen = |c: &serde_json::Value| c["model"].get("freeze_backbone_stages").cloned();
        assert_eq!(
            frozen(&p.train_config(&pri, Some(w))),
            Some(SMALL_FREEZE.into())
        );
        assert_eq!(frozen(&m), None);
        assert_eq!(m["epochs"], p.training.epochs_from_scratch);
        assert_eq!(p.train_config(&pri, Some(w))["epochs"], p.training.epochs);
        assert_eq!(frozen(&p.train_config(&pri, None)), None);
        let full = Plan::new(Scale::Full).train_config(&pri, Some(w));
        assert_eq!(frozen(&full), None);
        assert!(full.get("samples_per_epoch").is_none());
        assert!(full.get("cached_prefix_samples").is_none());
    }

    #[test]
    fn small_caches_the_frozen_prefix_of_the_pretrained_variants_only() {
        let p = Plan::new(Scale::Small);
        let w = std::path::Path::new("lite0.pth");
        let [pri, no_aug, masks] = VARIANTS;
        for v in [pri, no_aug] {
            let c = p.train_config(&v, Some(w));
            assert_eq!(c["cached_prefix_samples"], SMALL_CACHED_PREFIX_SAMPLES);
            // An epoch is a pass over the cache, not a slice of the loader.
            assert!(c.get("samples_per_epoch").is_none(), "{}", v.id);
        }
        // From scratch: nothing frozen, nothing cached, epochs cut by samples_per_epoch.
        for c in [p.train_config(&masks, Some(w)), p.train_config(&pri, None)] {
            assert!(c.get("cached_prefix_samples").is_none());
            assert_eq!(c["samples_per_epoch"], SMALL_SAMPLES_PER_EPOCH);
        }
    }
}
