//! The inference form of either backbone: every conv + BN pair folded into one biased
//! convolution, detached copies of the weights (no autograd state), optionally laid out
//! channels-last. Same arithmetic as the eval-mode `forward_t(x, false)` up to float
//! rounding (the fold reorders one multiply-add per output).
use super::layers::{ConvBn, FoldedConv, Layout};
use super::Frozen;
use tch::nn;
use tch::Tensor;

/// Squeeze-excitation (B0): the two 1×1 convolutions on the pooled vector, as matrices.
#[derive(Debug)]
pub(crate) struct FoldedSe {
    w1: Tensor,
    b1: Tensor,
    w2: Tensor,
    b2: Tensor,
}

impl FoldedSe {
    /// From the 1×1 conv layers `fc1` ([sq, C, 1, 1]) and `fc2` ([C, sq, 1, 1]).
    pub(crate) fn new(fc1: &nn::Conv2D, fc2: &nn::Conv2D) -> Self {
        tch::no_grad(|| {
            let mat = |c: &nn::Conv2D| c.ws.flatten(1, -1).detach().copy();
            let bias = |c: &nn::Conv2D| match &c.bs {
                Some(b) => b.detach().copy(),
                None => Tensor::zeros([c.ws.size()[0]], (c.ws.kind(), c.ws.device())),
            };
            FoldedSe {
                w1: mat(fc1),
                b1: bias(fc1),
                w2: mat(fc2),
                b2: bias(fc2),
            }
        })
    }

    /// Scales `x` ([N, C, H, W]) in place by its channel gates.
    fn apply(&self, x: &mut Tensor) {
        let s = x.mean_dim([2i64, 3].as_slice(), false, None);
        let mut s = s.linear(&self.w1, Some(&self.b1));
        let _ = s.silu_();
        let mut s = s.linear(&self.w2, Some(&self.b2));
        let _ = s.sigmoid_();
        let (n, c) = (s.size()[0], s.size()[1]);
        let _ = x.g_mul_(&s.view([n, c, 1, 1]));
    }
}

/// One inverted-residual block (MBConv / Lite block) in folded form.
#[derive(Debug)]
pub(crate) struct FoldedBlock {
    pub(crate) expand: Option<FoldedConv>,
    pub(crate) depthwise: FoldedConv,
    pub(crate) se: Option<FoldedSe>,
    pub(crate) project: FoldedConv,
    pub(crate) residual: bool,
}

impl FoldedBlock {
    fn forward(&self, x: &Tensor) -> Tensor {
        let mut h = match &self.expand {
            Some(e) => self.depthwise.forward(&e.forward(x)),
            None => self.depthwise.forward(x),
        };
        if let Some(se) = &self.se {
            se.apply(&mut h);
        }
        let mut h = self.project.forward(&h);
        if self.residual {
            h += x;
        }
        h
    }
}

/// Stem, blocks, head conv, global pool and the classifier, folded.
#[derive(Debug)]
pub struct FoldedBackbone {
    pub(crate) stem: FoldedConv,
    pub(crate) blocks: Vec<FoldedBlock>,
    pub(crate) head: FoldedConv,
    pub(crate) fc_w: Tensor,
    pub(crate) fc_b: Tensor,
    pub(crate) layout: Layout,
}

/// A backbone block that folds into a [`FoldedBlock`] (B0's MBConv, Lite0's block), so that
/// both backbones fold through the same two functions below.
pub(crate) trait FoldBlock {
    fn fold(&self, layout: Layout) -> FoldedBlock;
}

impl FoldedBackbone {
    /// The eval-mode network with BN folded into the convolutions (inference only).
    pub(crate) fn of<B: FoldBlock>(
        stem: &ConvBn,
        blocks: &[B],
        head: &ConvBn,
        fc: &nn::Linear,
        layout: Layout,
    ) -> Self {
        let (fc_w, fc_b) = FoldedBackbone::classifier(fc);
        FoldedBackbone {
            stem: stem.fold(layout),
            blocks: blocks.iter().map(|b| b.fold(layout)).collect(),
            head: head.fold(layout),
            fc_w,
            fc_b,
            layout,
        }
    }

    /// The classifier's weights, detached.
    pub(crate) fn classifier(fc: &nn::Linear) -> (Tensor, Tensor) {
        tch::no_grad(|| {
            let b = match &fc.bs {
                Some(b) => b.detach().copy(),
                None => Tensor::zeros([fc.ws.size()[0]], (fc.ws.kind(), fc.ws.device())),
            };
            (fc.ws.detach().copy(), b)
        })
    }

    pub fn layout(&self) -> Layout {
        self.layout
    }

    /// [N, C, H, W] normalised images → [N, classes] logits (eval mode). Call inside
    /// `tch::no_grad` when `x` may require grad; the weights themselves never do.
    pub fn forward(&self, x: &Tensor) -> Tensor {
        let x = self.layout.apply(x);
        let mut h = self.stem.forward(&x);
        for b in &self.blocks {
            h = b.forward(&h);
        }
        let h = self.head.forward(&h);
        h.mean_dim([2i64, 3].as_slice(), false, None)
            .linear(&self.fc_w, Some(&self.fc_b))
    }
}

/// The frozen leading part of a backbone (`ModelConfig::freeze_backbone_stages`) in folded
/// form, for training: frozen stages run without gradients on BatchNorm's running
/// statistics anyway, so the folded copy computes the same activations (up to float
/// rounding) in about half the time of the training graph at batch 32 on CPU (channels-last).
/// It copies the weights as they are when made: build it after loading them.
#[derive(Debug)]
pub(crate) struct FoldedPrefix {
    pub(crate) stem: FoldedConv,
    /// The leading frozen blocks.
    pub(crate) blocks: Vec<FoldedBlock>,
    /// The head conv, when it is frozen too.
    pub(crate) head: Option<FoldedConv>,
    pub(crate) layout: Layout,
}

impl FoldedPrefix {
    /// The frozen stages (`frozen`) folded from the weights as they are now; `None` when
    /// nothing is frozen.
    pub(crate) fn of<B: FoldBlock>(
        frozen: Frozen,
        stem: &ConvBn,
        blocks: &[B],
        head: &ConvBn,
        layout: Layout,
    ) -> Option<Self> {
        frozen.stem.then(|| FoldedPrefix {
            stem: stem.fold(layout),
            blocks: blocks[..frozen.blocks]
                .iter()
                .map(|b| b.fold(layout))
                .collect(),
            head: frozen.head.then(|| head.fold(layout)),
            layout,
        })
    }

    /// [N, C, H, W] images → the activations after the prefix, contiguous NCHW (what the
    /// trainable layers after it expect), without autograd.
    pub(crate) fn forward(&self, x: &Tensor) -> Tensor {
        tch::no_grad(|| {
            let mut h = self.stem.forward(&self.layout.apply(x));
            for b in &self.blocks {
                h = b.forward(&h);
            }
            if let Some(head) = &self.head {
                h = head.forward(&h);
            }
            h.contiguous()
        })
    }
}
