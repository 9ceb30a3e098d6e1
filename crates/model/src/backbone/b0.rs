//! torchvision's `efficientnet_b0`, parameter for parameter (`features.*`, `classifier.1`),
//! so a torchvision state dict loads without renaming.
use super::folded::{FoldBlock, FoldedBackbone, FoldedBlock, FoldedPrefix, FoldedSe};
use super::layers::{stochastic_depth, Act, BnParams, ConvBn, ConvSpec, Layout, Padding};
use super::{BackboneBlock, Frozen, Parts, PrefixSplit};
use tch::nn;
use tch::Tensor;

/// (expand ratio, kernel, stride, in, out, repeats) of the seven MBConv stages.
pub(crate) const STAGES: [(i64, i64, i64, i64, i64, i64); 7] = [
    (1, 3, 1, 32, 16, 1),
    (6, 3, 2, 16, 24, 2),
    (6, 5, 2, 24, 40, 2),
    (6, 3, 2, 40, 80, 3),
    (6, 5, 1, 80, 112, 3),
    (6, 5, 2, 112, 192, 4),
    (6, 3, 1, 192, 320, 1),
];

const BN: BnParams = BnParams {
    eps: 1e-5,
    momentum: 0.1,
};

#[derive(Debug)]
struct SqueezeExcite {
    fc1: nn::Conv2D,
    fc2: nn::Conv2D,
}

impl SqueezeExcite {
    fn new(p: nn::Path, channels: i64, squeeze: i64) -> Self {
        let conv = |p: nn::Path, i: i64, o: i64| {
            let fan_out = o as f64;
            let cfg = nn::ConvConfig {
                ws_init: nn::Init::Randn {
                    mean: 0.0,
                    stdev: (2.0 / fan_out).sqrt(),
                },
                bs_init: nn::Init::Const(0.0),
                ..Default::default()
            };
            nn::conv2d(p, i, o, 1, cfg)
        };
        SqueezeExcite {
            fc1: conv(&p / "fc1", channels, squeeze),
            fc2: conv(&p / "fc2", squeeze, channels),
        }
    }

    fn forward(&self, x: &Tensor) -> Tensor {
        let s = x
            .adaptive_avg_pool2d([1, 1])
            .apply(&self.fc1)
            .silu()
            .apply(&self.fc2)
            .sigmoid();
        x * s
    }
}

#[derive(Debug)]
pub(crate) struct MbConv {
    expand: Option<ConvBn>,
    depthwise: ConvBn,
    se: SqueezeExcite,
    project: ConvBn,
    residual: bool,
    drop_p: f64,
}

impl MbConv {
    fn new(
        p: nn::Path,
        expand: i64,
        k: i64,
        stride: i64,
        cin: i64,
        cout: i64,
        drop_p: f64,
    ) -> Self {
        let b = &p / "block";
        let hidden = cin * expand;
        let mut idx = 0;
        let mut next = || {
            let q = &b / idx;
            idx += 1;
            q
        };
        let expand = (expand != 1).then(|| {
            let q = next();
            let spec = ConvSpec {
                cin,
                cout: hidden,
                kernel: 1,
                stride: 1,
                groups: 1,
                act: Act::Silu,
            };
            ConvBn::new(&q / 0, &q / 1, spec, Padding::Symmetric, BN)
        });
        let q = next();
        let spec = ConvSpec {
            cin: hidden,
            cout: hidden,
            kernel: k,
            stride,
            groups: hidden,
            act: Act::Silu,
        };
        let depthwise = ConvBn::new(&q / 0, &q / 1, spec, Padding::Symmetric, BN);
        let se = SqueezeExcite::new(next(), hidden, (cin / 4).max(1));
        let q = next();
        let spec = ConvSpec {
            cin: hidden,
            cout,
            kernel: 1,
            stride: 1,
            groups: 1,
            act: Act::None,
        };
        let project = ConvBn::new(&q / 0, &q / 1, spec, Padding::Symmetric, BN);
        MbConv {
            expand,
            depthwise,
            se,
            project,
            residual: stride == 1 && cin == cout,
            drop_p,
        }
    }

    fn forward_t(&self, x: &Tensor, train: bool) -> Tensor {
        let h = match &self.expand {
            Some(e) => e.forward_t(x, train),
            None => x.shallow_clone(),
        };
        let h = self.depthwise.forward_t(&h, train);
        let h = self.se.forward(&h);
        let h = self.project.forward_t(&h, train);
        if self.residual {
            // In-place residual add, as torchvision's `result += input`.
            let mut h = stochastic_depth(h, self.drop_p, train);
            h += x;
            h
        } else {
            h
        }
    }
}

impl FoldBlock for MbConv {
    fn fold(&self, layout: Layout) -> FoldedBlock {
        FoldedBlock {
            expand: self.expand.as_ref().map(|e| e.fold(layout)),
            depthwise: self.depthwise.fold(layout),
            se: Some(FoldedSe::new(&self.se.fc1, &self.se.fc2)),
            project: self.project.fold(layout),
            residual: self.residual,
        }
    }
}

#[derive(Debug)]
pub struct EfficientNetB0 {
    stem: ConvBn,
    blocks: Vec<MbConv>,
    head: ConvBn,
    classifier: nn::Linear,
    dropout: f64,
    /// Training-time freeze (set by `Backbone::new` from the config).
    pub(crate) frozen: Frozen,
    /// The frozen part folded (`fold_frozen`), run instead of its layers when present.
    prefix: Option<FoldedPrefix>,
}

impl EfficientNetB0 {
    pub fn new(
        p: nn::Path,
        in_channels: i64,
        num_classes: i64,
        dropout: f64,
        sd_prob: f64,
    ) -> Self {
        let f = &p / "features";
        let stem0 = &f / 0;
        let spec = ConvSpec {
            cin: in_channels,
            cout: 32,
            kernel: 3,
            stride: 2,
            groups: 1,
            act: Act::Silu,
        };
        let stem = ConvBn::new(&stem0 / 0, &stem0 / 1, spec, Padding::Symmetric, BN);
        let total: i64 = STAGES.iter().map(|s| s.5).sum();
        let mut blocks = Vec::new();
        let mut id = 0;
        for (si, &(e, k, s, cin, cout, reps)) in STAGES.iter().enumerate() {
            let stage = &f / (si + 1);
            for r in 0..reps {
                let (bin, bs) = if r == 0 { (cin, s) } else { (cout, 1) };
                let drop_p = sd_prob * id as f64 / total as f64;
                blocks.push(MbConv::new(&stage / r, e, k, bs, bin, cout, drop_p));
                id += 1;
            }
        }
        let h = &f / 8;
        let spec = ConvSpec {
            cin: 320,
            cout: 1280,
            kernel: 1,
            stride: 1,
            groups: 1,
            act: Act::Silu,
        };
        let head = ConvBn::new(&h / 0, &h / 1, spec, Padding::Symmetric, BN);
        // torchvision: classifier Linear weight uniform ±1/sqrt(out), bias 0.
        let bound = 1.0 / (num_classes as f64).sqrt();
        let classifier = nn::linear(
            &p / "classifier" / 1,
            1280,
            num_classes,
            nn::LinearConfig {
                ws_init: nn::Init::Uniform {
                    lo: -bound,
                    up: bound,
                },
                bs_init: Some(nn::Init::Const(0.0)),
                bias: true,
            },
        );
        EfficientNetB0 {
            stem,
            blocks,
            head,
            classifier,
            dropout,
            frozen: Frozen::default(),
            prefix: None,
        }
    }

    /// The eval-mode network with BN folded into the convolutions (inference only).
    pub fn fold(&self, layout: Layout) -> FoldedBackbone {
        FoldedBackbone::of(
            &self.stem,
            &self.blocks,
            &self.head,
            &self.classifier,
            layout,
        )
    }
}

impl PrefixSplit for EfficientNetB0 {
    type Block = MbConv;
    fn parts(&self) -> Parts<'_, MbConv> {
        Parts {
            stem: &self.stem,
            blocks: &self.blocks,
            head: &self.head,
            classifier: &self.classifier,
            dropout: self.dropout,
            frozen: self.frozen,
            prefix: self.prefix.as_ref(),
        }
    }
    fn set_prefix(&mut self, prefix: Option<FoldedPrefix>) {
        self.prefix = prefix;
    }
}

impl BackboneBlock for MbConv {
    fn forward_t(&self, x: &Tensor, train: bool) -> Tensor {
        MbConv::forward_t(self, x, train)
    }
}
