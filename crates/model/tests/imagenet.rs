//! The Lite0 backbone with the genuine ImageNet weights classifies scikit-image's
//! `chelsea` as class 285 (Egyptian cat), with the reference implementation's top-5.
mod common;

use common::{run_reference, torch_python};
use priboot_model::backbone::Backbone;
use priboot_model::preprocess::{imagenet_preset, RgbImage};
use priboot_model::weights::{load_prefixed, read_tensors};
use priboot_model::{BackboneKind, ModelConfig};
use std::path::PathBuf;
use tch::{nn, Device};

#[test]
fn lite0_classifies_chelsea_like_the_reference() {
    let Some(py) = torch_python() else { return };
    priboot_model::set_threads(2);
    let weights =
        PathBuf::from(std::env::var("PRIBOOT_LITE0_WEIGHTS").expect("PRIBOOT_LITE0_WEIGHTS"));
    let out = run_reference(&py, &["imagenet", weights.to_str().unwrap()]);
    let reference: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let png = PathBuf::from(reference["png"].as_str().unwrap());

    let cfg = ModelConfig::with_backbone(BackboneKind::EfficientnetLite0);
    let vs = nn::VarStore::new(Device::Cpu);
    let net = Backbone::new(vs.root(), &cfg);
    let report = load_prefixed(&vs, "", &read_tensors(&weights).unwrap(), &weights).unwrap();
    assert!(report.loaded > 200);

    let x = imagenet_preset(
        &RgbImage::read_png(&png).unwrap().to_tensor(Device::Cpu),
        &cfg,
    )
    .unwrap();
    let p = tch::no_grad(|| net.forward_t(&x, false)).softmax(1, tch::Kind::Float);
    let (vals, idx) = p.topk(5, 1, true, true);
    let ours: Vec<(i64, f64)> = (0..5)
        .map(|i| (idx.int64_value(&[0, i]), vals.double_value(&[0, i])))
        .collect();
    eprintln!("Rust top-5: {ours:?}");
    eprintln!("reference : {}", reference["top5"]);
    assert_eq!(ours[0].0, 285, "chelsea should be class 285 (Egyptian cat)");
    for (i, (c, pr)) in ours.iter().enumerate() {
        let r = &reference["top5"][i];
        assert_eq!(*c, r[0].as_i64().unwrap(), "top-5 class {i} differs");
        assert!(
            (pr - r[1].as_f64().unwrap()).abs() < 1e-4,
            "probability {i} differs: {pr} vs {}",
            r[1]
        );
    }
}
