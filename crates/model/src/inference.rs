//! The driving-time forward pass: one checkpoint, batch 1, no autograd, BatchNorm folded
//! into the convolutions (a detached copy of the weights made once), channels-last
//! activations if asked, and input / output buffers allocated once and reused every step.
//!
//! ```no_run
//! # fn main() -> priboot_model::Result<()> {
//! use priboot_model::{inference::Inference, Layout, Model};
//! let model = Model::load("ckpt".as_ref(), priboot_model::tch::Device::Cpu)?;
//! let mut inf = Inference::new(model, Layout::ChannelsLast);
//! inf.image_input().fill(0.0); // [C, H, W], normalised as in training
//! inf.measurements_input().fill(0.0);
//! let out = inf.run()?;
//! println!("{:?} {}", out.waypoints, out.speed);
//! # Ok(()) }
//! ```
use crate::backbone::{FoldedBackbone, Layout};
use crate::error::{ModelError, Result};
use crate::model::Model;
use crate::net::Prediction;
use tch::{Device, Kind, Tensor};

/// What one step predicts, on the host.
#[derive(Debug, Clone, PartialEq)]
pub struct StepOutput {
    /// `num_waypoints` ego-frame points (x forward, y right), metres, cumulative.
    pub waypoints: Vec<[f32; 2]>,
    /// The speed head.
    pub speed: f32,
}

/// A model frozen for driving. The inputs live in host tensors that the caller fills in
/// place (`image_input`, `measurements_input`); on a GPU they are copied over once a step.
pub struct Inference {
    model: Model,
    backbone: FoldedBackbone,
    image: Tensor,
    vm: Tensor,
    device_inputs: Option<(Tensor, Tensor)>,
    waypoints: Vec<f32>,
}

impl Inference {
    /// Folds `model`'s backbone as it is now (its weights are not changed).
    pub fn new(model: Model, layout: Layout) -> Inference {
        let c = model.config();
        let (ch, s, m, n) = (c.in_channels, c.crop_size, c.measurements, c.num_waypoints);
        let host = (Kind::Float, Device::Cpu);
        let image = Tensor::zeros([1, ch, s, s], host);
        let vm = Tensor::zeros([1, m], host);
        let device = model.device();
        let device_inputs = (device != Device::Cpu).then(|| {
            (
                Tensor::zeros([1, ch, s, s], (Kind::Float, device)),
                Tensor::zeros([1, m], (Kind::Float, device)),
            )
        });
        let backbone = model.net.fold_backbone(layout);
        Inference {
            model,
            backbone,
            image,
            vm,
            device_inputs,
            waypoints: vec![0.0; 2 * n as usize],
        }
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    pub fn layout(&self) -> Layout {
        self.backbone.layout()
    }

    /// The image input, CHW f32 (`in_channels × crop × crop`), written in place.
    pub fn image_input(&mut self) -> &mut [f32] {
        host_slice(&mut self.image)
    }

    /// The measurement vector input (`measurements` values), written in place.
    pub fn measurements_input(&mut self) -> &mut [f32] {
        host_slice(&mut self.vm)
    }

    /// The folded forward on batched tensors already on the model's device (for checks
    /// and benchmarks; the agent uses `run`).
    pub fn predict(&self, image: &Tensor, vm: &Tensor) -> Result<Prediction> {
        tch::no_grad(|| self.model.net.forward_folded(&self.backbone, image, vm))
    }

    /// One forward on the current inputs.
    pub fn run(&mut self) -> Result<StepOutput> {
        let p = match &self.device_inputs {
            None => self.predict(&self.image, &self.vm)?,
            Some((image, vm)) => {
                let (mut image, mut vm) = (image.shallow_clone(), vm.shallow_clone());
                tch::no_grad(|| {
                    image.copy_(&self.image);
                    vm.copy_(&self.vm);
                });
                self.predict(&image, &vm)?
            }
        };
        let err = |e: tch::TchError| ModelError::Input(format!("reading the prediction: {e}"));
        let n = self.waypoints.len();
        p.waypoints
            .to_device(Device::Cpu)
            .f_copy_data(&mut self.waypoints, n)
            .map_err(err)?;
        let speed = p
            .speed
            .to_device(Device::Cpu)
            .f_double_value(&[0, 0])
            .map_err(err)? as f32;
        Ok(StepOutput {
            waypoints: self
                .waypoints
                .chunks_exact(2)
                .map(|w| [w[0], w[1]])
                .collect(),
            speed,
        })
    }
}

/// A mutable view of a contiguous f32 CPU tensor's elements.
fn host_slice(t: &mut Tensor) -> &mut [f32] {
    debug_assert!(t.is_contiguous() && t.kind() == Kind::Float && t.device() == Device::Cpu);
    let n = t.numel();
    // SAFETY: the tensor is a contiguous f32 CPU tensor created by `Inference::new` and held
    // only by it (never shared or resized), so its storage holds `n` f32 values that stay
    // valid, and no other reference exists, while the `&mut` borrow of the owner lasts.
    unsafe { std::slice::from_raw_parts_mut(t.data_ptr() as *mut f32, n) }
}

/// This process's CPU time (user + system, all threads), seconds: for timing libtorch on a
/// shared machine, where wall time mostly measures the other processes.
pub fn process_cpu_time_s() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec through a valid pointer.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
    if rc != 0 {
        return f64::NAN;
    }
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}
