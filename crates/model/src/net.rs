//! The PRIBOOT network (facts §4): backbone → 1000 logits → Linear + LayerNorm + Tanh (f_img);
//! measurement MLP (f_vm); trajectory branch → GRU h0; speed branch on f_img; a GRUCell
//! unrolled `num_waypoints` times on (previous waypoint, target point), accumulating offsets.
//! Parameter names are the authors' state_dict keys, so their `model.pt` maps one to one.
use crate::backbone::{linear, Backbone, FoldedBackbone, Layout};
use crate::config::ModelConfig;
use crate::error::{ModelError, Result};
use tch::nn::{self, Module};
use tch::{Device, Kind, Tensor};

/// What the network predicts for a batch.
#[derive(Debug)]
pub struct Prediction {
    /// [B, num_waypoints, 2]: ego frame (x forward, y right), metres, cumulative.
    pub waypoints: Tensor,
    /// [B, 1]: the speed head (trained as an auxiliary target; unused when driving).
    pub speed: Tensor,
}

#[derive(Debug)]
struct GruCell {
    w_ih: Tensor,
    w_hh: Tensor,
    b_ih: Tensor,
    b_hh: Tensor,
}

impl GruCell {
    /// PyTorch `nn.GRUCell` parameters (gate order r, z, n) and its default init.
    fn new(p: nn::Path, input: i64, hidden: i64) -> Self {
        let k = 1.0 / (hidden as f64).sqrt();
        let init = nn::Init::Uniform { lo: -k, up: k };
        GruCell {
            w_ih: p.var("weight_ih", &[3 * hidden, input], init),
            w_hh: p.var("weight_hh", &[3 * hidden, hidden], init),
            b_ih: p.var("bias_ih", &[3 * hidden], init),
            b_hh: p.var("bias_hh", &[3 * hidden], init),
        }
    }

    fn step(&self, x: &Tensor, h: &Tensor) -> Tensor {
        x.gru_cell(
            h,
            &self.w_ih,
            &self.w_hh,
            Some(&self.b_ih),
            Some(&self.b_hh),
        )
    }
}

#[derive(Debug)]
pub struct PribootNet {
    cfg: ModelConfig,
    backbone: Backbone,
    img_linear: nn::Linear,
    img_norm: nn::LayerNorm,
    vm1: nn::Linear,
    vm2: nn::Linear,
    traj: [nn::Linear; 3],
    speed: [nn::Linear; 3],
    gru: GruCell,
    out: nn::Linear,
}

impl PribootNet {
    /// Builds the network's variables under `root` (use `vs.root()`), randomly initialised
    /// the way PyTorch would. Load weights afterwards (see `weights` / `Checkpoint`).
    pub fn new(root: &nn::Path, cfg: &ModelConfig) -> Result<Self> {
        cfg.validate()?;
        let ie = root / "image_encoder";
        let backbone = Backbone::new(&ie / "encoder", cfg);
        let img_linear = linear(&ie / "linear" / 0, cfg.backbone_out, cfg.image_features);
        let img_norm = nn::layer_norm(
            &ie / "linear" / 1,
            vec![cfg.image_features],
            Default::default(),
        );
        let vm = root / "vm_encoder" / "encoder";
        let vm1 = linear(&vm / 0, cfg.measurements, cfg.measurement_hidden);
        let vm2 = linear(&vm / 2, cfg.measurement_hidden, cfg.measurement_hidden);
        let t = root / "trajectory_branch";
        let state = cfg.image_features + cfg.measurement_hidden;
        let traj = [
            linear(&t / 0, state, cfg.trajectory_hidden),
            linear(&t / 2, cfg.trajectory_hidden, cfg.trajectory_hidden),
            linear(&t / 4, cfg.trajectory_hidden, cfg.gru_hidden),
        ];
        let s = root / "speed_branch";
        let speed = [
            linear(&s / 0, cfg.image_features, cfg.speed_hidden),
            linear(&s / 2, cfg.speed_hidden, cfg.speed_hidden),
            linear(&s / 5, cfg.speed_hidden, 1),
        ];
        // GRU input: the previous waypoint (2) and the target point (2).
        let gru = GruCell::new(root / "decoder_traj", 4, cfg.gru_hidden);
        let out = linear(root / "output_traj", cfg.gru_hidden, 2);
        Ok(PribootNet {
            cfg: cfg.clone(),
            backbone,
            img_linear,
            img_norm,
            vm1,
            vm2,
            traj,
            speed,
            gru,
            out,
        })
    }

    pub fn config(&self) -> &ModelConfig {
        &self.cfg
    }

    /// `image`: [B, in_channels, crop, crop] float, already normalised (see `preprocess`);
    /// `vm`: [B, measurements] float (facts §3 order; target point at `target_point_index`).
    /// `train` switches BatchNorm to batch statistics and enables dropout / stochastic depth.
    pub fn forward_t(&self, image: &Tensor, vm: &Tensor, train: bool) -> Result<Prediction> {
        self.check_inputs(image, vm)?;
        let logits = self.backbone.forward_t(image, train);
        Ok(self.head_t(&logits, vm, train))
    }

    /// The eval-mode forward on the BatchNorm-folded copy of the backbone (see
    /// `inference::Inference`, which makes the copy once): equal to
    /// `forward_t(image, vm, false)` up to float rounding.
    pub fn forward_folded(
        &self,
        backbone: &FoldedBackbone,
        image: &Tensor,
        vm: &Tensor,
    ) -> Result<Prediction> {
        self.check_inputs(image, vm)?;
        let logits = backbone.forward(image);
        Ok(self.head_t(&logits, vm, false))
    }

    /// A folded copy of the backbone as it is now (eval mode; later training does not
    /// reach it).
    pub fn fold_backbone(&self, layout: Layout) -> FoldedBackbone {
        self.backbone.fold(layout)
    }

    /// Runs the backbone's frozen stages folded from now on (`Backbone::fold_frozen`); the
    /// trainer calls it after loading the weights.
    pub fn fold_frozen_backbone(&mut self, layout: Layout) {
        self.backbone.fold_frozen(layout)
    }

    /// Whether the backbone runs a folded frozen prefix (`fold_frozen_backbone` with
    /// `freeze_backbone_stages` >= 1): what [`Self::prefix_activations`] needs.
    pub fn has_frozen_prefix(&self) -> bool {
        self.backbone.has_frozen_prefix()
    }

    /// The activations after the backbone's folded frozen prefix (see
    /// `fold_frozen_backbone`), computed once and fed to [`Self::forward_after_prefix`]
    /// as often as wanted (the trainer's caches): `None` when nothing is frozen or the
    /// prefix was not folded.
    pub fn prefix_activations(&self, image: &Tensor, vm: &Tensor) -> Result<Option<Tensor>> {
        self.check_inputs(image, vm)?;
        Ok(self.backbone.frozen_prefix(image))
    }

    /// The network on the frozen prefix's activations `h` (from
    /// [`Self::prefix_activations`]) instead of images: `forward_t(image, vm, train)` is
    /// this on `prefix_activations(image, vm)`, the same operations on the same tensors.
    pub fn forward_after_prefix(&self, h: &Tensor, vm: &Tensor, train: bool) -> Result<Prediction> {
        let vs = vm.size();
        let c = &self.cfg;
        if h.dim() != 4 || vs.len() != 2 || vs[1] != c.measurements || vs[0] != h.size()[0] {
            return Err(ModelError::Input(format!(
                "prefix activations must be [B, C, H, W] with measurements [B, {}], got {:?} and {:?}",
                c.measurements,
                h.size(),
                vs
            )));
        }
        let logits = self
            .backbone
            .forward_after_prefix(h, train)
            .ok_or_else(|| {
                ModelError::Input(
                    "the network has no folded frozen prefix (freeze_backbone_stages 0, or \
                 fold_frozen_backbone not called)"
                        .into(),
                )
            })?;
        Ok(self.head_t(&logits, vm, train))
    }

    /// Everything after the backbone's logits.
    fn head_t(&self, logits: &Tensor, vm: &Tensor, train: bool) -> Prediction {
        let f_img = logits.apply(&self.img_linear).apply(&self.img_norm).tanh();
        let f_vm = vm.apply(&self.vm1).relu().apply(&self.vm2).relu();
        let speed = f_img
            .apply(&self.speed[0])
            .relu()
            .apply(&self.speed[1])
            .dropout(self.cfg.speed_dropout, train)
            .relu()
            .apply(&self.speed[2]);
        let state = Tensor::cat(&[&f_img, &f_vm], 1);
        let mut h = state
            .apply(&self.traj[0])
            .relu()
            .apply(&self.traj[1])
            .relu()
            .apply(&self.traj[2])
            .relu();
        let target = vm.narrow(1, self.cfg.target_point_index, 2);
        let b = vm.size()[0];
        let mut x = Tensor::zeros([b, 2], (vm.kind(), vm.device()));
        let mut wps = Vec::with_capacity(self.cfg.num_waypoints as usize);
        for _ in 0..self.cfg.num_waypoints {
            let input = Tensor::cat(&[&x, &target], 1);
            h = self.gru.step(&input, &h);
            x = &x + self.out.forward(&h);
            wps.push(x.shallow_clone());
        }
        Prediction {
            waypoints: Tensor::stack(&wps, 1),
            speed,
        }
    }

    fn check_inputs(&self, image: &Tensor, vm: &Tensor) -> Result<()> {
        let is = image.size();
        let vs = vm.size();
        let c = &self.cfg;
        if is.len() != 4 || is[1] != c.in_channels {
            return Err(ModelError::Input(format!(
                "image must be [B, {}, H, W], got {:?}",
                c.in_channels, is
            )));
        }
        if vs.len() != 2 || vs[1] != c.measurements || vs[0] != is[0] {
            return Err(ModelError::Input(format!(
                "measurements must be [{}, {}], got {:?}",
                is[0], c.measurements, vs
            )));
        }
        if image.kind() != Kind::Float || vm.kind() != Kind::Float {
            return Err(ModelError::Input(
                "image and measurements must be float32".into(),
            ));
        }
        Ok(())
    }
}

/// Parses `cpu`, `cuda`, `cuda:N`, or `auto` (CUDA when libtorch sees a GPU).
pub fn parse_device(s: &str) -> Result<Device> {
    match s {
        "cpu" => Ok(Device::Cpu),
        "auto" => Ok(if crate::cuda::cuda_available() {
            Device::Cuda(0)
        } else {
            Device::Cpu
        }),
        "cuda" => cuda(0),
        _ => match s.strip_prefix("cuda:").map(str::parse::<usize>) {
            Some(Ok(i)) => cuda(i),
            _ => Err(ModelError::Input(format!(
                "unknown device {s:?} (cpu, cuda, cuda:N, auto)"
            ))),
        },
    }
}

fn cuda(i: usize) -> Result<Device> {
    if crate::cuda::cuda_available() && (i as i64) < tch::Cuda::device_count() {
        Ok(Device::Cuda(i))
    } else {
        Err(ModelError::Input(format!(
            "cuda:{i} requested but libtorch sees {} CUDA device(s)",
            if tch::Cuda::is_available() {
                tch::Cuda::device_count()
            } else {
                0
            }
        )))
    }
}
