//! Reading tensors from PyTorch files (pickled `.pth` of any `torch.save` vintage via
//! `pytorch-reader`, or safetensors) and copying them into the VarStore by name.
use crate::error::{ModelError, Result};
use pytorch_reader::{DType, PytorchReader};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use tch::{nn, Kind, Tensor};

/// Every float tensor in `path`, by state-dict key. Integer buffers such as BatchNorm's
/// `num_batches_tracked` are skipped: nothing here uses them.
pub fn read_tensors(path: &Path) -> Result<BTreeMap<String, Tensor>> {
    if !path.is_file() {
        return Err(ModelError::weights(path, "no such file"));
    }
    let is_safetensors = path.extension().is_some_and(|e| e == "safetensors");
    let mut out = BTreeMap::new();
    if is_safetensors {
        for (name, t) in
            Tensor::read_safetensors(path).map_err(|e| ModelError::weights(path, e.to_string()))?
        {
            if t.is_floating_point() {
                out.insert(name, t.to_kind(Kind::Float));
            }
        }
        return Ok(out);
    }
    let reader = PytorchReader::new(path).map_err(|e| ModelError::weights(path, e.to_string()))?;
    for (name, t) in reader.tensors() {
        let kind = match t.dtype() {
            DType::F32 => Kind::Float,
            DType::F64 => Kind::Double,
            DType::F16 => Kind::Half,
            DType::BF16 => Kind::BFloat16,
            _ => continue,
        };
        let bytes = t
            .read()
            .map_err(|e| ModelError::weights(path, e.to_string()))?;
        let shape: Vec<i64> = t.shape().iter().map(|&d| d as i64).collect();
        let tensor = Tensor::f_from_data_size(&bytes, &shape, kind)
            .map_err(|e| ModelError::weights(path, format!("{name}: {e}")))?;
        out.insert(name.clone(), tensor.to_kind(Kind::Float));
    }
    Ok(out)
}

/// How a load went: how many variables were filled.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LoadReport {
    pub loaded: usize,
}

/// Copies `tensors` into every variable of `vs` whose name starts with `prefix`
/// (the file's keys are the variable names without the prefix). Fails, naming the
/// file and the keys, if a variable is missing from the file, a shape differs, or the
/// file holds float tensors that no variable takes (a different architecture).
pub fn load_prefixed(
    vs: &nn::VarStore,
    prefix: &str,
    tensors: &BTreeMap<String, Tensor>,
    path: &Path,
) -> Result<LoadReport> {
    let vars = vs.variables();
    let mut missing = Vec::new();
    let mut used = BTreeSet::new();
    let mut loaded = 0;
    let mut names: Vec<&String> = vars.keys().filter(|k| k.starts_with(prefix)).collect();
    names.sort();
    for name in names {
        let key = &name[prefix.len()..];
        let Some(src) = tensors.get(key) else {
            missing.push(key.to_string());
            continue;
        };
        let mut dst = vars[name].shallow_clone();
        if src.size() != dst.size() {
            return Err(ModelError::weights(
                path,
                format!(
                    "{key}: shape {:?} in the file, {:?} in the model",
                    src.size(),
                    dst.size()
                ),
            ));
        }
        tch::no_grad(|| dst.copy_(&src.to_device(dst.device())));
        used.insert(key);
        loaded += 1;
    }
    if !missing.is_empty() {
        return Err(ModelError::weights(
            path,
            format!(
                "{} model tensor(s) missing from the file, e.g. {}",
                missing.len(),
                list(&missing)
            ),
        ));
    }
    let unused: Vec<String> = tensors
        .keys()
        .filter(|k| !used.contains(k.as_str()))
        .cloned()
        .collect();
    if !unused.is_empty() {
        return Err(ModelError::weights(
            path,
            format!(
                "{} tensor(s) in the file fit no model variable, e.g. {}",
                unused.len(),
                list(&unused)
            ),
        ));
    }
    Ok(LoadReport { loaded })
}

fn list(keys: &[String]) -> String {
    let head: Vec<&str> = keys.iter().take(4).map(String::as_str).collect();
    head.join(", ")
}
