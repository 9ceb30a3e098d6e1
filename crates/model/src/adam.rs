//! Adam as `torch.optim.Adam` computes it (L2 weight decay added to the gradient, bias-
//! corrected moments), over the model's trainable variables in name order, with its state
//! in plain tensors so a checkpoint can hold it and a resumed run continues bit for bit.
//! (tch's optimizer wraps libtorch's and cannot save its moments.)
use crate::error::{ModelError, Result};
use std::path::Path;
use tch::{nn, Kind, Tensor};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdamConfig {
    pub lr: f64,
    pub beta1: f64,
    pub beta2: f64,
    pub eps: f64,
    /// L2 penalty added to each gradient (PyTorch Adam's `weight_decay`).
    pub weight_decay: f64,
}

impl Default for AdamConfig {
    fn default() -> Self {
        AdamConfig {
            lr: 1e-4,
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-8,
            weight_decay: 0.0,
        }
    }
}

/// The optimiser: one (m, v) pair per trainable variable.
pub struct Adam {
    pub cfg: AdamConfig,
    names: Vec<String>,
    params: Vec<Tensor>,
    m: Vec<Tensor>,
    v: Vec<Tensor>,
    /// Optimiser steps taken.
    pub step: i64,
}

impl Adam {
    /// Over every trainable variable of `vs`, sorted by name (a stable order).
    pub fn new(vs: &nn::VarStore, cfg: AdamConfig) -> Adam {
        let mut named: Vec<(String, Tensor)> = vs
            .variables()
            .into_iter()
            .filter(|(_, t)| t.requires_grad())
            .collect();
        named.sort_by(|a, b| a.0.cmp(&b.0));
        let (names, params): (Vec<String>, Vec<Tensor>) = named.into_iter().unzip();
        let zeros = |p: &Tensor| Tensor::zeros_like(p).set_requires_grad(false);
        let m = params.iter().map(zeros).collect();
        let v = params.iter().map(zeros).collect();
        Adam {
            cfg,
            names,
            params,
            m,
            v,
            step: 0,
        }
    }

    pub fn zero_grad(&mut self) {
        for p in &mut self.params {
            p.zero_grad();
        }
    }

    /// Scales the gradients so their global L2 norm is at most `max_norm` (as
    /// `torch.nn.utils.clip_grad_norm_`); returns the norm before clipping.
    pub fn clip_grad_norm(&mut self, max_norm: f64) -> f64 {
        let grads: Vec<Tensor> = self
            .params
            .iter()
            .map(Tensor::grad)
            .filter(Tensor::defined)
            .collect();
        if grads.is_empty() {
            return 0.0;
        }
        let total = tch::no_grad(|| {
            let sq: Vec<Tensor> = grads
                .iter()
                .map(|g| g.to_kind(Kind::Float).pow_tensor_scalar(2).sum(Kind::Float))
                .collect();
            Tensor::stack(&sq, 0).sum(Kind::Float).sqrt()
        })
        .double_value(&[]);
        let coef = max_norm / (total + 1e-6);
        if coef < 1.0 {
            tch::no_grad(|| {
                for mut g in grads {
                    let _ = g.f_mul_scalar_(coef);
                }
            });
        }
        total
    }

    /// One Adam update from the accumulated gradients.
    pub fn step(&mut self) {
        self.step += 1;
        let c = self.cfg;
        let bc1 = 1.0 - c.beta1.powi(self.step as i32);
        let bc2 = 1.0 - c.beta2.powi(self.step as i32);
        tch::no_grad(|| {
            for ((p, m), v) in self.params.iter_mut().zip(&mut self.m).zip(&mut self.v) {
                let g = p.grad();
                if !g.defined() {
                    continue;
                }
                let g = if c.weight_decay != 0.0 {
                    &g + &*p * c.weight_decay
                } else {
                    g
                };
                // The same in-place sequence as libtorch's single-tensor Adam.
                let _ = m.f_lerp_(&g, 1.0 - c.beta1);
                let _ = v.f_mul_scalar_(c.beta2);
                let _ = v.f_addcmul_(&(&g * (1.0 - c.beta2)), &g);
                let mut denom = v.sqrt();
                let _ = denom.f_div_scalar_(bc2.sqrt());
                let _ = denom.f_add_scalar_(c.eps);
                let _ = p.f_addcdiv_(&(&*m * (-c.lr / bc1)), &denom);
            }
        });
    }

    /// Writes the moments (`m.<var>`, `v.<var>`) as safetensors; the step count goes into
    /// the caller's JSON state.
    pub fn save(&self, path: &Path) -> Result<()> {
        let mut named: Vec<(String, Tensor)> = Vec::with_capacity(2 * self.names.len());
        for (i, n) in self.names.iter().enumerate() {
            named.push((format!("m.{n}"), self.m[i].shallow_clone()));
            named.push((format!("v.{n}"), self.v[i].shallow_clone()));
        }
        Tensor::write_safetensors(&named, path)
            .map_err(|e| ModelError::weights(path, e.to_string()))
    }

    /// Restores the moments saved by [`Adam::save`] and the step count.
    pub fn load(&mut self, path: &Path, step: i64) -> Result<()> {
        let tensors: std::collections::HashMap<String, Tensor> = Tensor::read_safetensors(path)
            .map_err(|e| ModelError::weights(path, e.to_string()))?
            .into_iter()
            .collect();
        if tensors.len() != 2 * self.names.len() {
            return Err(ModelError::weights(
                path,
                format!(
                    "{} optimiser tensors, the model needs {}",
                    tensors.len(),
                    2 * self.names.len()
                ),
            ));
        }
        for (i, n) in self.names.iter().enumerate() {
            for (prefix, dst) in [("m", &mut self.m[i]), ("v", &mut self.v[i])] {
                let key = format!("{prefix}.{n}");
                let src = tensors
                    .get(&key)
                    .ok_or_else(|| ModelError::weights(path, format!("{key} missing")))?;
                if src.size() != dst.size() {
                    return Err(ModelError::weights(
                        path,
                        format!(
                            "{key}: shape {:?}, the model has {:?}",
                            src.size(),
                            dst.size()
                        ),
                    ));
                }
                tch::no_grad(|| dst.copy_(&src.to_device(dst.device())));
            }
        }
        self.step = step;
        Ok(())
    }
}
