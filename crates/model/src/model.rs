//! `Model`: the network plus the VarStore that owns its weights, with checkpoint I/O.
//! This is what the trainer and the agent hold.
use crate::config::ModelConfig;
use crate::error::{ModelError, Result};
use crate::net::{Prediction, PribootNet};
use crate::weights::{load_prefixed, read_tensors, LoadReport};
use std::path::{Path, PathBuf};
use tch::{nn, Device, Tensor};

/// Prefix of the backbone's variables in the full model.
pub const BACKBONE_PREFIX: &str = "image_encoder.encoder.";
pub const CONFIG_FILE: &str = "config.json";
pub const WEIGHTS_FILE: &str = "model.safetensors";

pub struct Model {
    pub vs: nn::VarStore,
    pub net: PribootNet,
}

impl Model {
    /// A freshly initialised network on `device` (from scratch).
    pub fn new(cfg: &ModelConfig, device: Device) -> Result<Self> {
        let vs = nn::VarStore::new(device);
        let net = PribootNet::new(&vs.root(), cfg)?;
        Ok(Model { vs, net })
    }

    pub fn config(&self) -> &ModelConfig {
        self.net.config()
    }

    pub fn device(&self) -> Device {
        self.vs.device()
    }

    /// Loads pretrained backbone weights: a torchvision `efficientnet_b0` state dict
    /// (`.pth` or `.safetensors`) or the Lite0 ImageNet `.pth`, by the backbone's own keys.
    pub fn load_backbone(&mut self, path: &Path) -> Result<LoadReport> {
        let tensors = read_tensors(path)?;
        load_prefixed(&self.vs, BACKBONE_PREFIX, &tensors, path)
    }

    /// Loads a full-model state dict (the authors' key names) from `.pth` or `.safetensors`.
    pub fn load_state_dict(&mut self, path: &Path) -> Result<LoadReport> {
        let tensors = read_tensors(path)?;
        load_prefixed(&self.vs, "", &tensors, path)
    }

    /// Writes `dir/config.json` and `dir/model.safetensors` (creates `dir`).
    pub fn save(&self, dir: &Path) -> Result<()> {
        std::fs::create_dir_all(dir).map_err(|e| ModelError::io(dir, e))?;
        let cfg_path = dir.join(CONFIG_FILE);
        std::fs::write(&cfg_path, self.config().to_json_pretty() + "\n")
            .map_err(|e| ModelError::io(&cfg_path, e))?;
        let w = dir.join(WEIGHTS_FILE);
        self.vs
            .save(&w)
            .map_err(|e| ModelError::weights(&w, e.to_string()))?;
        Ok(())
    }

    /// Opens a checkpoint: a directory holding `config.json` + `model.safetensors`, or the
    /// `.safetensors` file itself with `config.json` beside it. Weights go to `device`.
    pub fn load(checkpoint: &Path, device: Device) -> Result<Self> {
        let (cfg_path, w_path) = checkpoint_files(checkpoint)?;
        let cfg = ModelConfig::from_json_file(&cfg_path)?;
        let mut model = Model::new(&cfg, device)?;
        model.load_state_dict(&w_path)?;
        Ok(model)
    }

    /// Trainable parameter count (BatchNorm running statistics excluded).
    pub fn num_parameters(&self) -> i64 {
        self.vs
            .trainable_variables()
            .iter()
            .map(Tensor::numel)
            .sum::<usize>() as i64
    }

    /// Eval-mode forward without autograd.
    pub fn predict(&self, image: &Tensor, vm: &Tensor) -> Result<Prediction> {
        tch::no_grad(|| self.net.forward_t(image, vm, false))
    }
}

/// (`config.json`, weights) paths of a checkpoint given as a directory or weights file.
pub fn checkpoint_files(checkpoint: &Path) -> Result<(PathBuf, PathBuf)> {
    let (dir, weights) = if checkpoint.is_dir() {
        (checkpoint.to_path_buf(), checkpoint.join(WEIGHTS_FILE))
    } else {
        let dir = checkpoint
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default();
        (dir, checkpoint.to_path_buf())
    };
    let cfg = dir.join(CONFIG_FILE);
    for p in [&cfg, &weights] {
        if !p.is_file() {
            return Err(ModelError::io(
                p,
                std::io::Error::new(std::io::ErrorKind::NotFound, "checkpoint file not found"),
            ));
        }
    }
    Ok((cfg, weights))
}
