//! Shape, size, config and checkpoint tests on tiny inputs (no Python needed).
use priboot_model::draw::BevGeometry;
use priboot_model::preprocess::{area_resize, bev_input, imagenet_preset};
use priboot_model::{BackboneKind, Measurements, Model, ModelConfig, ModelError, RoadCommand};
use tch::{Device, Kind, Tensor};

fn tiny_inputs(cfg: &ModelConfig, b: i64, px: i64) -> (Tensor, Tensor) {
    tch::manual_seed(7);
    let image = Tensor::randn([b, cfg.in_channels, px, px], (Kind::Float, Device::Cpu));
    let vm = Tensor::rand([b, cfg.measurements], (Kind::Float, Device::Cpu));
    (image, vm)
}

#[test]
fn b0_parameter_count_matches_the_authors_network() {
    // facts §4.2: torchvision B0 5,288,548 + heads 503,267.
    let m = Model::new(&ModelConfig::default(), Device::Cpu).unwrap();
    assert_eq!(m.num_parameters(), 5_288_548 + 503_267);
}

#[test]
fn lite0_parameter_count() {
    // Lite0 ImageNet classifier (4,652,008) + the same heads.
    let cfg = ModelConfig::with_backbone(BackboneKind::EfficientnetLite0);
    let m = Model::new(&cfg, Device::Cpu).unwrap();
    assert_eq!(m.num_parameters(), 4_652_008 + 503_267);
}

#[test]
fn forward_shapes_follow_the_config() {
    for backbone in [
        BackboneKind::EfficientnetB0,
        BackboneKind::EfficientnetLite0,
    ] {
        let cfg = ModelConfig {
            backbone,
            num_waypoints: 6,
            ..ModelConfig::default()
        };
        let m = Model::new(&cfg, Device::Cpu).unwrap();
        let (image, vm) = tiny_inputs(&cfg, 2, 32);
        let p = m.predict(&image, &vm).unwrap();
        assert_eq!(p.waypoints.size(), [2, 6, 2]);
        assert_eq!(p.speed.size(), [2, 1]);
        // Offsets accumulate: waypoint k+1 - waypoint k is the k+1-th GRU output, so the
        // cumulative sum of the differences reproduces the waypoints.
        let diffs = p.waypoints.diff(1, 1, None::<Tensor>, None::<Tensor>);
        assert_eq!(diffs.size(), [2, 5, 2]);
    }
}

#[test]
fn masks_variant_takes_14_channels() {
    let cfg = ModelConfig {
        in_channels: 14,
        ..ModelConfig::default()
    };
    let m = Model::new(&cfg, Device::Cpu).unwrap();
    let (image, vm) = tiny_inputs(&cfg, 1, 32);
    assert_eq!(m.predict(&image, &vm).unwrap().waypoints.size(), [1, 4, 2]);
    let rgb = Tensor::zeros([1, 3, 32, 32], (Kind::Float, Device::Cpu));
    assert!(matches!(m.predict(&rgb, &vm), Err(ModelError::Input(_))));
}

#[test]
fn target_point_feeds_the_decoder() {
    let cfg = ModelConfig::default();
    let m = Model::new(&cfg, Device::Cpu).unwrap();
    let (image, vm) = tiny_inputs(&cfg, 1, 32);
    let a = m.predict(&image, &vm).unwrap().waypoints;
    let vm2 = vm.copy();
    let _ = vm2.narrow(1, 3, 1).fill_(40.0);
    let b = m.predict(&image, &vm2).unwrap().waypoints;
    assert!((a - b).abs().max().double_value(&[]) > 1e-6);
}

#[test]
fn bad_inputs_are_errors_not_panics() {
    let m = Model::new(&ModelConfig::default(), Device::Cpu).unwrap();
    let image = Tensor::zeros([2, 3, 32, 32], (Kind::Float, Device::Cpu));
    let vm = Tensor::zeros([2, 10], (Kind::Float, Device::Cpu));
    assert!(matches!(m.predict(&image, &vm), Err(ModelError::Input(_))));
    let vm = Tensor::zeros([3, 11], (Kind::Float, Device::Cpu));
    assert!(matches!(m.predict(&image, &vm), Err(ModelError::Input(_))));
}

#[test]
fn checkpoint_round_trip_gives_identical_outputs() {
    let cfg = ModelConfig {
        backbone: BackboneKind::EfficientnetLite0,
        gru_hidden: 64,
        ..Default::default()
    };
    let m = Model::new(&cfg, Device::Cpu).unwrap();
    let dir = std::env::temp_dir().join(format!("priboot-model-ckpt-{}", std::process::id()));
    m.save(&dir).unwrap();
    let back = Model::load(&dir, Device::Cpu).unwrap();
    assert_eq!(back.config(), &cfg);
    let (image, vm) = tiny_inputs(&cfg, 2, 32);
    let (a, b) = (
        m.predict(&image, &vm).unwrap(),
        back.predict(&image, &vm).unwrap(),
    );
    assert_eq!(
        (a.waypoints - b.waypoints).abs().max().double_value(&[]),
        0.0
    );
    // Loading through the weights file path works too.
    assert!(Model::load(&dir.join("model.safetensors"), Device::Cpu).is_ok());
    // A checkpoint of another architecture is refused with the file named.
    let other = ModelConfig {
        gru_hidden: 128,
        ..cfg
    };
    let mut wrong = Model::new(&other, Device::Cpu).unwrap();
    let err = wrong
        .load_state_dict(&dir.join("model.safetensors"))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("model.safetensors") && err.contains("shape"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn config_json_errors_name_the_file() {
    let dir = std::env::temp_dir().join(format!("priboot-model-cfg-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("config.json");
    std::fs::write(&p, r#"{"backbone": "efficientnet_b0", "gru_hiden": 3}"#).unwrap();
    let err = ModelConfig::from_json_file(&p).unwrap_err().to_string();
    assert!(
        err.contains("config.json") && err.contains("gru_hiden"),
        "{err}"
    );
    std::fs::write(&p, r#"{"num_waypoints": 0}"#).unwrap();
    assert!(ModelConfig::from_json_file(&p)
        .unwrap_err()
        .to_string()
        .contains("num_waypoints"));
    std::fs::write(
        &p,
        r#"{"backbone": "efficientnet_lite0", "num_waypoints": 8}"#,
    )
    .unwrap();
    let cfg = ModelConfig::from_json_file(&p).unwrap();
    assert_eq!(
        (cfg.backbone, cfg.num_waypoints, cfg.gru_hidden),
        (BackboneKind::EfficientnetLite0, 8, 128)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn measurement_vector_order_and_units() {
    let m = Measurements {
        speed_mps: 10.0,
        speed_limit_kmh: 60.0,
        block_time_s: 5.0,
        target_point_m: (30.0, -2.5),
        command: "lanefollow".parse::<RoadCommand>().unwrap(),
    };
    let v = m.to_vector();
    assert!((v[0] - 0.3).abs() < 1e-6);
    assert!((v[1] - 0.5).abs() < 1e-6);
    assert!((v[2] - 0.25).abs() < 1e-6);
    assert_eq!((v[3], v[4]), (30.0, -2.5));
    assert_eq!(&v[5..], &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
    assert!("uturn".parse::<RoadCommand>().is_err());
}

#[test]
fn area_resize_averages_pixel_areas() {
    // 4 → 2 averages pairs; 3 → 2 weights the middle pixel half into each output.
    let x = Tensor::from_slice(&[1f32, 3., 5., 7.]).view([1, 1, 1, 4]);
    let y = area_resize(&x, 1, 2);
    assert_eq!(
        Vec::<f32>::try_from(y.flatten(0, -1)).unwrap(),
        vec![2.0, 6.0]
    );
    let x = Tensor::from_slice(&[0f32, 3., 6.]).view([1, 1, 1, 3]);
    let y: Vec<f32> = area_resize(&x, 1, 2).flatten(0, -1).try_into().unwrap();
    assert!(
        (y[0] - 1.0).abs() < 1e-6 && (y[1] - 5.0).abs() < 1e-6,
        "{y:?}"
    );
}

#[test]
fn preset_crops_the_centre_and_normalises() {
    let cfg = ModelConfig::default();
    // A 1000×800 BEV with one white pixel at the ego (row 700, col 400).
    let bev = Tensor::zeros([1, 3, 1000, 800], (Kind::Float, Device::Cpu));
    let _ = bev.narrow(2, 700, 1).narrow(3, 400, 1).fill_(1.0);
    let x = bev_input(&bev, &cfg).unwrap();
    assert_eq!(x.size(), [1, 3, 224, 224]);
    // facts §2.1: ego at (row 179.2, col 128) in 256², (163.2, 112) after the crop.
    let brightest = x
        .get(0)
        .get(0)
        .flatten(0, -1)
        .argmax(0, false)
        .int64_value(&[]);
    assert_eq!((brightest / 224, brightest % 224), (163, 112));
    let bg = x.double_value(&[0, 0, 0, 0]);
    assert!((bg - (-0.485 / 0.229)).abs() < 1e-5);
    // A small image cannot be cropped to 224.
    let small = Tensor::zeros([1, 3, 100, 100], (Kind::Float, Device::Cpu));
    let small_cfg = ModelConfig {
        resize_size: 100,
        ..cfg.clone()
    };
    assert!(imagenet_preset(&small, &small_cfg).is_err());
}

#[test]
fn bev_geometry_maps_ego_metres_to_pixels() {
    let g = BevGeometry::PRIBOOT;
    assert_eq!(g.to_pixel(0.0, 0.0), (700.0, 400.0));
    assert_eq!(g.to_pixel(10.0, 2.0), (600.0, 420.0));
    let s = BevGeometry::scaled_to(256, 256);
    assert!((s.to_pixel(0.0, 0.0).0 - 179.2).abs() < 1e-9);
}
