//! Forward (batch 1 and 32, eval, no grad) and AdamW training step (batch 16) of the
//! PRIBOOT network with the B0 backbone at 224 px on CPU; medians in ms. Run through
//! `scripts/bench_model.sh`, which times PyTorch eager with the same shapes and threads.
use priboot_model::{Batch, Model, ModelConfig, TrainConfig, Trainer};
use std::time::Instant;
use tch::{Device, Kind, Tensor};

fn median_ms(n: usize, mut f: impl FnMut()) -> f64 {
    f(); // warm-up
    let mut t: Vec<f64> = (0..n)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

fn inputs(b: i64) -> (Tensor, Tensor) {
    let o = (Kind::Float, Device::Cpu);
    (Tensor::randn([b, 3, 224, 224], o), Tensor::rand([b, 11], o))
}

fn main() {
    let threads: i32 = std::env::var("PRIBOOT_TORCH_THREADS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(2);
    priboot_model::set_threads(threads);
    tch::manual_seed(0);
    let model = Model::new(&ModelConfig::default(), Device::Cpu).expect("model");
    for (b, n) in [(1, 10), (32, 3)] {
        let (image, vm) = inputs(b);
        let ms = median_ms(n, || {
            model.predict(&image, &vm).expect("forward");
        });
        println!(
            "rust   forward b={b:<2}   {ms:9.1} ms  ({:.1} ms/sample)",
            ms / b as f64
        );
    }
    let (image, vm) = inputs(16);
    let batch = Batch {
        image,
        vm,
        waypoints: Tensor::rand([16, 4, 2], (Kind::Float, Device::Cpu)),
        speed: Tensor::rand([16, 1], (Kind::Float, Device::Cpu)),
    };
    let mut trainer = Trainer::new(&model, TrainConfig::default()).expect("trainer");
    let ms = median_ms(3, || {
        trainer.step(&model, &batch).expect("step");
    });
    println!(
        "rust   train  b=16   {ms:9.1} ms  ({:.1} ms/sample)",
        ms / 16.0
    );
}
