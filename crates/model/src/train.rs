//! One training step: L1 on waypoints plus a weighted L1 on the speed head, AdamW.
//! (The authors ship no training code; the loss follows their unused `weighted_mae`
//! helper and the `speed_weight` of their config, facts §6.)
use crate::error::Result;
use crate::model::Model;
use crate::net::Prediction;
use tch::nn::{self, OptimizerConfig};
use tch::{Reduction, Tensor};

/// A batch on the model's device.
#[derive(Debug)]
pub struct Batch {
    /// [B, C, crop, crop], preprocessed.
    pub image: Tensor,
    /// [B, measurements].
    pub vm: Tensor,
    /// [B, num_waypoints, 2] target waypoints, ego frame, metres.
    pub waypoints: Tensor,
    /// [B, 1] target speed (normalised like vm[0]).
    pub speed: Tensor,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrainConfig {
    pub lr: f64,
    pub weight_decay: f64,
    pub speed_weight: f64,
}

impl Default for TrainConfig {
    fn default() -> Self {
        TrainConfig {
            lr: 1e-4,
            weight_decay: 0.01,
            speed_weight: 0.05,
        }
    }
}

/// mean|Δwaypoints| + speed_weight · mean|Δspeed|.
pub fn loss(pred: &Prediction, batch: &Batch, speed_weight: f64) -> Tensor {
    let wp = pred.waypoints.l1_loss(&batch.waypoints, Reduction::Mean);
    let sp = pred.speed.l1_loss(&batch.speed, Reduction::Mean);
    wp + sp * speed_weight
}

pub struct Trainer {
    opt: nn::Optimizer,
    cfg: TrainConfig,
}

impl Trainer {
    /// AdamW (β 0.9/0.999, eps 1e-8: PyTorch's defaults) over the model's trainable variables.
    pub fn new(model: &Model, cfg: TrainConfig) -> Result<Self> {
        let adamw = nn::AdamW {
            beta1: 0.9,
            beta2: 0.999,
            wd: cfg.weight_decay,
            eps: 1e-8,
            amsgrad: false,
        };
        let opt = adamw.build(&model.vs, cfg.lr)?;
        Ok(Trainer { opt, cfg })
    }

    /// Forward in training mode, backward, one optimiser step; returns the loss.
    pub fn step(&mut self, model: &Model, batch: &Batch) -> Result<f64> {
        let pred = model.net.forward_t(&batch.image, &batch.vm, true)?;
        let l = loss(&pred, batch, self.cfg.speed_weight);
        self.opt.backward_step(&l);
        Ok(l.double_value(&[]))
    }

    pub fn set_lr(&mut self, lr: f64) {
        self.opt.set_lr(lr);
    }
}

/// Per-waypoint weights `linspace(start, end, n)` (the authors' unused `weighted_mae`).
pub fn waypoint_weights(n: i64, start: f64, end: f64) -> Vec<f32> {
    (0..n)
        .map(|i| {
            if n == 1 {
                start as f32
            } else {
                (start + (end - start) * i as f64 / (n - 1) as f64) as f32
            }
        })
        .collect()
}

/// The three loss terms of one batch (scalar tensors).
#[derive(Debug)]
pub struct LossTerms {
    /// `waypoints + speed_weight · speed`.
    pub total: Tensor,
    /// Temporally weighted L1: mean over all elements of w_k·|pred − gt|.
    pub waypoints: Tensor,
    /// Mean |pred − gt| of the speed head.
    pub speed: Tensor,
}

/// The training objective: temporally weighted L1 on the waypoints (weights
/// `linspace(start, end, N)`, mean over all elements) plus `speed_weight` × L1 on speed.
pub fn weighted_loss(
    pred: &Prediction,
    batch: &Batch,
    weights: (f64, f64),
    speed_weight: f64,
) -> LossTerms {
    let n = pred.waypoints.size()[1];
    let w = Tensor::from_slice(&waypoint_weights(n, weights.0, weights.1))
        .to_device(pred.waypoints.device())
        .view([1, n, 1]);
    let wp = ((&pred.waypoints - &batch.waypoints).abs() * w).mean(tch::Kind::Float);
    let sp = pred.speed.l1_loss(&batch.speed, Reduction::Mean);
    LossTerms {
        total: &wp + &sp * speed_weight,
        waypoints: wp,
        speed: sp,
    }
}
