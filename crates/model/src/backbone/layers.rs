//! Building blocks shared by both EfficientNet flavours: conv + BN + activation, and
//! stochastic depth.
use tch::nn::{self, ModuleT};
use tch::Tensor;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Act {
    None,
    Silu,
    Relu6,
}

impl Act {
    /// In place, as torchvision's `inplace=True` activations: it saves one activation-sized
    /// allocation per layer, and autograd allows it (BN's backward does not need its output).
    pub fn apply(self, mut x: Tensor) -> Tensor {
        match self {
            Act::None => x,
            Act::Silu => x.silu_(),
            Act::Relu6 => x.clamp_(0.0, 6.0),
        }
    }
}

/// BatchNorm constants: torchvision uses PyTorch's defaults, the TF-ported Lite0 its own.
#[derive(Debug, Clone, Copy)]
pub struct BnParams {
    pub eps: f64,
    pub momentum: f64,
}

/// Padding rule of the convolutions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Padding {
    /// (k-1)/2 on every side (torchvision).
    Symmetric,
    /// TensorFlow "SAME": output = ceil(input/stride), any odd extra pixel goes right/bottom.
    TfSame,
}

#[derive(Debug)]
pub struct ConvBn {
    conv: nn::Conv2D,
    bn: nn::BatchNorm,
    act: Act,
    kernel: i64,
    stride: i64,
    groups: i64,
    padding: Padding,
    eps: f64,
}

pub struct ConvSpec {
    pub cin: i64,
    pub cout: i64,
    pub kernel: i64,
    pub stride: i64,
    pub groups: i64,
    pub act: Act,
}

impl ConvBn {
    /// `conv_path`/`bn_path` differ between layouts (`0`/`1` in torchvision, named in Lite0).
    pub fn new(
        conv_path: nn::Path,
        bn_path: nn::Path,
        s: ConvSpec,
        padding: Padding,
        bn: BnParams,
    ) -> Self {
        let pad = match padding {
            Padding::Symmetric => (s.kernel - 1) / 2,
            Padding::TfSame => 0,
        };
        // torchvision's init: kaiming normal, fan_out, for every conv.
        let fan_out = (s.cout * s.kernel * s.kernel) as f64;
        let cfg = nn::ConvConfig {
            stride: s.stride,
            padding: pad,
            groups: s.groups,
            bias: false,
            ws_init: nn::Init::Randn {
                mean: 0.0,
                stdev: (2.0 / fan_out).sqrt(),
            },
            ..Default::default()
        };
        let conv = nn::conv2d(conv_path, s.cin, s.cout, s.kernel, cfg);
        let eps = bn.eps;
        let bn_cfg = nn::BatchNormConfig {
            eps,
            momentum: bn.momentum,
            ..Default::default()
        };
        let bn = nn::batch_norm2d(bn_path, s.cout, bn_cfg);
        ConvBn {
            conv,
            bn,
            act: s.act,
            kernel: s.kernel,
            stride: s.stride,
            groups: s.groups,
            padding,
            eps,
        }
    }

    /// The eval-mode layer as one biased convolution: BN's affine map on running statistics,
    /// `y = (x - mean) * gamma / sqrt(var + eps) + beta`, folded into the conv's weights
    /// (scaled per output channel) and a bias. A detached copy: later changes to the
    /// variables (training) do not reach it.
    pub fn fold(&self, layout: Layout) -> FoldedConv {
        tch::no_grad(|| {
            let bn = &self.bn;
            let scale = match &bn.ws {
                Some(g) => g / (&bn.running_var + self.eps).sqrt(),
                None => (&bn.running_var + self.eps).sqrt().reciprocal(),
            };
            let mut bias = -&bn.running_mean * &scale;
            if let Some(b) = &bn.bs {
                bias += b;
            }
            let weight = &self.conv.ws * scale.view([-1, 1, 1, 1]);
            // TF "same" padding with stride 1 and an odd kernel is (k-1)/2 on every side,
            // so only strided TF layers need the explicit pad.
            let (padding, pre_pad) = match self.padding {
                Padding::Symmetric => ((self.kernel - 1) / 2, false),
                Padding::TfSame if self.stride == 1 && self.kernel % 2 == 1 => {
                    ((self.kernel - 1) / 2, false)
                }
                Padding::TfSame => (0, true),
            };
            FoldedConv {
                weight: layout.apply(&weight).detach(),
                bias: bias.detach(),
                kernel: self.kernel,
                stride: self.stride,
                padding,
                pre_pad,
                groups: self.groups,
                act: self.act,
            }
        })
    }

    pub fn forward_t(&self, x: &Tensor, train: bool) -> Tensor {
        let y = match self.padding {
            Padding::Symmetric => x.apply(&self.conv),
            Padding::TfSame => tf_same_pad(x, self.kernel, self.stride).apply(&self.conv),
        };
        self.act.apply(y.apply_t(&self.bn, train))
    }
}

/// Memory layout of the inference path's activations and weights.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Layout {
    /// NCHW contiguous (PyTorch's default).
    #[default]
    Contiguous,
    /// NHWC strides on NCHW-shaped tensors: PyTorch's `channels_last`, which libtorch's CPU
    /// convolutions (oneDNN) run natively, and which propagates through the elementwise ops.
    ChannelsLast,
}

impl Layout {
    /// `x` ([N, C, H, W]) laid out this way (a copy only when the strides differ).
    pub fn apply(self, x: &Tensor) -> Tensor {
        match self {
            Layout::Contiguous => x.contiguous(),
            Layout::ChannelsLast => x.permute([0, 2, 3, 1]).contiguous().permute([0, 3, 1, 2]),
        }
    }
}

/// A conv + eval-mode BN + activation folded into one biased convolution (see
/// [`ConvBn::fold`]); inference only.
#[derive(Debug)]
pub struct FoldedConv {
    weight: Tensor,
    bias: Tensor,
    kernel: i64,
    stride: i64,
    padding: i64,
    /// TF "same" padding computed from the input size (strided Lite0 layers).
    pre_pad: bool,
    groups: i64,
    act: Act,
}

impl FoldedConv {
    pub fn forward(&self, x: &Tensor) -> Tensor {
        let y = if self.pre_pad {
            tf_same_pad(x, self.kernel, self.stride).conv2d(
                &self.weight,
                Some(&self.bias),
                [self.stride; 2],
                [0; 2],
                [1; 2],
                self.groups,
            )
        } else {
            x.conv2d(
                &self.weight,
                Some(&self.bias),
                [self.stride; 2],
                [self.padding; 2],
                [1; 2],
                self.groups,
            )
        };
        self.act.apply(y)
    }
}

/// Zero-pads `x` ([N,C,H,W]) so that a k×k conv of stride s gives ceil(H/s)×ceil(W/s).
fn tf_same_pad(x: &Tensor, k: i64, s: i64) -> Tensor {
    let size = x.size();
    let pad_for = |i: i64| {
        let out = (i + s - 1) / s;
        ((out - 1) * s + k - i).max(0)
    };
    let (ph, pw) = (pad_for(size[2]), pad_for(size[3]));
    if ph == 0 && pw == 0 {
        return x.shallow_clone();
    }
    x.constant_pad_nd([pw / 2, pw - pw / 2, ph / 2, ph - ph / 2])
}

/// Drops whole residual branches per sample in training ("row" mode), scaling survivors
/// by 1/(1-p), exactly what torchvision's `StochasticDepth` computes.
pub fn stochastic_depth(x: Tensor, p: f64, train: bool) -> Tensor {
    if !train || p == 0.0 {
        return x;
    }
    let survival = 1.0 - p;
    let n = x.size()[0];
    let noise = Tensor::empty([n, 1, 1, 1], (x.kind(), x.device())).bernoulli_float_(survival);
    x * (noise / survival)
}

/// Linear layer with PyTorch's default init bounds (uniform ±1/sqrt(fan_in) for both).
pub fn linear(p: nn::Path, cin: i64, cout: i64) -> nn::Linear {
    let bound = 1.0 / (cin as f64).sqrt();
    nn::linear(
        p,
        cin,
        cout,
        nn::LinearConfig {
            ws_init: nn::Init::Uniform {
                lo: -bound,
                up: bound,
            },
            bs_init: Some(nn::Init::Uniform {
                lo: -bound,
                up: bound,
            }),
            bias: true,
        },
    )
}

/// Global average pool to [N, C].
pub fn global_pool(x: &Tensor) -> Tensor {
    x.adaptive_avg_pool2d([1, 1]).flatten(1, -1)
}

/// Implemented so that a `ConvBn` can sit in a `Vec<Box<dyn ModuleT>>` if ever needed.
impl ModuleT for ConvBn {
    fn forward_t(&self, xs: &Tensor, train: bool) -> Tensor {
        ConvBn::forward_t(self, xs, train)
    }
}
