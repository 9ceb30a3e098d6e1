//! Image backbones. Each ends in ImageNet-style logits, which is what PRIBOOT feeds on.
mod b0;
mod layers;
mod lite0;

pub use b0::EfficientNetB0;
pub use layers::linear;
pub use lite0::EfficientNetLite0;

use crate::config::{BackboneKind, ModelConfig};
use tch::{nn, Tensor};

#[derive(Debug)]
pub enum Backbone {
    B0(EfficientNetB0),
    Lite0(EfficientNetLite0),
}

impl Backbone {
    pub fn new(p: nn::Path, cfg: &ModelConfig) -> Self {
        let (c, n, d, sd) = (
            cfg.in_channels,
            cfg.backbone_out,
            cfg.classifier_dropout,
            cfg.stochastic_depth,
        );
        match cfg.backbone {
            BackboneKind::EfficientnetB0 => Backbone::B0(EfficientNetB0::new(p, c, n, d, sd)),
            BackboneKind::EfficientnetLite0 => {
                Backbone::Lite0(EfficientNetLite0::new(p, c, n, d, sd))
            }
        }
    }

    /// [N, C, H, W] normalised images → [N, backbone_out] logits.
    pub fn forward_t(&self, x: &Tensor, train: bool) -> Tensor {
        match self {
            Backbone::B0(m) => m.forward_t(x, train),
            Backbone::Lite0(m) => m.forward_t(x, train),
        }
    }
}
