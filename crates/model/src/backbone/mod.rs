//! Image backbones. Each ends in ImageNet-style logits, which is what PRIBOOT feeds on.
mod b0;
mod folded;
mod layers;
mod lite0;

pub use b0::EfficientNetB0;
pub use folded::FoldedBackbone;
pub use layers::{linear, Layout};
pub use lite0::EfficientNetLite0;

use crate::config::{BackboneKind, ModelConfig};
use b0::STAGES;
use folded::{FoldBlock, FoldedPrefix};
use layers::ConvBn;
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
        let frozen = Frozen::of(cfg.freeze_backbone_stages);
        match cfg.backbone {
            BackboneKind::EfficientnetB0 => {
                let mut m = EfficientNetB0::new(p, c, n, d, sd);
                m.frozen = frozen;
                Backbone::B0(m)
            }
            BackboneKind::EfficientnetLite0 => {
                let mut m = EfficientNetLite0::new(p, c, n, d, sd);
                m.frozen = frozen;
                Backbone::Lite0(m)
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

impl Backbone {
    /// The eval-mode backbone with BatchNorm folded into the convolutions: a detached
    /// copy for inference (see `backbone::FoldedBackbone`).
    pub fn fold(&self, layout: Layout) -> FoldedBackbone {
        match self {
            Backbone::B0(m) => m.fold(layout),
            Backbone::Lite0(m) => m.fold(layout),
        }
    }
    /// From now on runs the stages frozen by `freeze_backbone_stages` as a BN-folded,
    /// detached copy of their current weights (training speed; same activations up to float
    /// rounding). Call once the weights are loaded: later changes to them do not reach it.
    pub fn fold_frozen(&mut self, layout: Layout) {
        match self {
            Backbone::B0(m) => m.fold_frozen(layout),
            Backbone::Lite0(m) => m.fold_frozen(layout),
        }
    }

    /// Whether `fold_frozen` made a folded frozen prefix (some stages are frozen).
    pub fn has_frozen_prefix(&self) -> bool {
        match self {
            Backbone::B0(m) => m.has_frozen_prefix(),
            Backbone::Lite0(m) => m.has_frozen_prefix(),
        }
    }

    /// The activations after the folded frozen prefix (`fold_frozen`), without autograd;
    /// `None` when nothing is frozen or `fold_frozen` was not called.
    pub fn frozen_prefix(&self, x: &Tensor) -> Option<Tensor> {
        match self {
            Backbone::B0(m) => m.frozen_prefix(x),
            Backbone::Lite0(m) => m.frozen_prefix(x),
        }
    }

    /// The rest of the backbone on the folded prefix's activations: `forward_t(x, train)`
    /// equals this on `frozen_prefix(x)`. `None` without a folded prefix.
    pub fn forward_after_prefix(&self, h: &Tensor, train: bool) -> Option<Tensor> {
        match self {
            Backbone::B0(m) => m.forward_after_prefix(h, train),
            Backbone::Lite0(m) => m.forward_after_prefix(h, train),
        }
    }
}

/// One MBConv block of either backbone.
pub(crate) trait BackboneBlock: FoldBlock {
    fn forward_t(&self, x: &Tensor, train: bool) -> Tensor;
}

/// What the prefix/rest split reads of a backbone: its layers in order, its freeze and its
/// folded prefix.
pub(crate) struct Parts<'a, B> {
    pub stem: &'a ConvBn,
    pub blocks: &'a [B],
    pub head: &'a ConvBn,
    pub classifier: &'a nn::Linear,
    pub dropout: f64,
    pub frozen: Frozen,
    pub prefix: Option<&'a FoldedPrefix>,
}

/// A backbone whose frozen leading stages can run as one folded prefix
/// (`fold_frozen`): the split between the prefix and the rest, written once for both
/// backbones. `forward_t(x, train)` is `forward_after_prefix` on `frozen_prefix(x)`.
pub(crate) trait PrefixSplit {
    type Block: BackboneBlock;
    fn parts(&self) -> Parts<'_, Self::Block>;
    fn set_prefix(&mut self, prefix: Option<FoldedPrefix>);

    /// Folds the frozen stages from the weights as they are now, so that `forward_t` runs
    /// them as one detached, BN-folded copy; no-op when nothing is frozen.
    fn fold_frozen(&mut self, layout: Layout) {
        let p = self.parts();
        let prefix = FoldedPrefix::of(p.frozen, p.stem, p.blocks, p.head, layout);
        self.set_prefix(prefix);
    }

    /// Frozen leading parts (`ModelConfig::freeze_backbone_stages`) run as in eval:
    /// folded when `fold_frozen` made the copy, else the layers without gradients.
    fn forward_t(&self, x: &Tensor, train: bool) -> Tensor {
        let parts = self.parts();
        match parts.prefix {
            Some(p) => after_prefix(&parts, p, p.forward(x), train),
            None => {
                let h = run_part(train, parts.frozen.stem, |t| parts.stem.forward_t(x, t));
                run_from_block(&parts, h, 0, false, train)
            }
        }
    }

    fn has_frozen_prefix(&self) -> bool {
        self.parts().prefix.is_some()
    }

    /// The activations after the folded frozen prefix, without autograd.
    fn frozen_prefix(&self, x: &Tensor) -> Option<Tensor> {
        self.parts().prefix.map(|p| p.forward(x))
    }

    /// The layers after the folded prefix on its activations `h`.
    fn forward_after_prefix(&self, h: &Tensor, train: bool) -> Option<Tensor> {
        let parts = self.parts();
        let p = parts.prefix?;
        Some(after_prefix(&parts, p, h.shallow_clone(), train))
    }
}

fn after_prefix<B: BackboneBlock>(
    parts: &Parts<'_, B>,
    p: &FoldedPrefix,
    h: Tensor,
    train: bool,
) -> Tensor {
    run_from_block(parts, h, parts.frozen.blocks, p.head.is_some(), train)
}

/// Blocks `first..`, the head conv unless `head_done`, pool, dropout, classifier.
fn run_from_block<B: BackboneBlock>(
    parts: &Parts<'_, B>,
    mut h: Tensor,
    first: usize,
    head_done: bool,
    train: bool,
) -> Tensor {
    let f = parts.frozen;
    for (i, b) in parts.blocks.iter().enumerate().skip(first) {
        h = run_part(train, i < f.blocks, |t| b.forward_t(&h, t));
    }
    if !head_done {
        h = run_part(train, f.head, |t| parts.head.forward_t(&h, t));
    }
    let h = layers::global_pool(&h);
    h.dropout(parts.dropout, train).apply(parts.classifier)
}

/// The parts a training-time freeze of the first `stages` feature stages covers
/// (`ModelConfig::freeze_backbone_stages`: 0 the stem, 1-7 the MBConv stages, 8 the head).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Frozen {
    pub stem: bool,
    /// Leading MBConv blocks (all stages' blocks in order).
    pub blocks: usize,
    pub head: bool,
}

impl Frozen {
    pub fn of(stages: i64) -> Frozen {
        let mbconv_stages = (stages - 1).clamp(0, STAGES.len() as i64) as usize;
        Frozen {
            stem: stages >= 1,
            blocks: STAGES[..mbconv_stages].iter().map(|s| s.5 as usize).sum(),
            head: stages >= 9,
        }
    }
}

/// Runs one part of the backbone: as usual, or, for a frozen part in training, without
/// gradients and with BatchNorm on its running statistics.
pub(crate) fn run_part(train: bool, frozen: bool, f: impl FnOnce(bool) -> Tensor) -> Tensor {
    if train && frozen {
        tch::no_grad(|| f(false))
    } else {
        f(train)
    }
}

/// Name prefixes (below the backbone's own path, each ending in `.`) of the variables a
/// freeze of `cfg.freeze_backbone_stages` covers: what the trainer keeps out of the optimiser.
pub fn frozen_var_prefixes(cfg: &ModelConfig) -> Vec<String> {
    let f = Frozen::of(cfg.freeze_backbone_stages);
    let mut v = Vec::new();
    match cfg.backbone {
        BackboneKind::EfficientnetB0 => {
            // torchvision numbering: features.0 stem, features.1-7 stages, features.8 head.
            for s in 0..cfg.freeze_backbone_stages.clamp(0, 9) {
                v.push(format!("features.{s}."));
            }
        }
        BackboneKind::EfficientnetLite0 => {
            if f.stem {
                v.extend(["_conv_stem.".to_string(), "_bn0.".to_string()]);
            }
            v.extend((0..f.blocks).map(|i| format!("_blocks.{i}.")));
            if f.head {
                v.extend(["_conv_head.".to_string(), "_bn1.".to_string()]);
            }
        }
    }
    v
}

#[cfg(test)]
mod freeze_tests {
    use super::*;

    #[test]
    fn stages_map_to_blocks() {
        assert_eq!(Frozen::of(0), Frozen::default());
        assert_eq!(
            Frozen::of(1),
            Frozen {
                stem: true,
                blocks: 0,
                head: false
            }
        );
        // Stem + stages 1-3 (1 + 2 + 2 blocks).
        assert_eq!(Frozen::of(4).blocks, 5);
        assert_eq!(Frozen::of(8).blocks, 16);
        assert!(Frozen::of(9).head && !Frozen::of(8).head);
        let lite = ModelConfig {
            backbone: BackboneKind::EfficientnetLite0,
            freeze_backbone_stages: 2,
            ..ModelConfig::default()
        };
        assert_eq!(
            frozen_var_prefixes(&lite),
            ["_conv_stem.", "_bn0.", "_blocks.0."]
        );
    }
}
