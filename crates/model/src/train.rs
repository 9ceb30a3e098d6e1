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
