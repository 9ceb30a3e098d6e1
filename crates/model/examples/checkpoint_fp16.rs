//! Copies a checkpoint with its weights stored as float16 (half the bytes), for shipping
//! small models (`assets/demo-model`). `Model::load` reads them back as float32. Prints the
//! largest change in the network's predictions on a few random inputs, so the cost of the
//! rounding is stated, not assumed.
//!
//! `cargo run --release -p priboot-model --example checkpoint_fp16 -- IN_DIR OUT_DIR`
use priboot_model::model::{checkpoint_files, CONFIG_FILE, WEIGHTS_FILE};
use priboot_model::tch::{Device, Kind, Tensor};
use priboot_model::Model;
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [input, output] = args.as_slice() else {
        return Err("usage: checkpoint_fp16 IN_CHECKPOINT_DIR OUT_DIR".into());
    };
    let (input, output) = (PathBuf::from(input), PathBuf::from(output));
    let (cfg, weights) = checkpoint_files(&input)?;
    std::fs::create_dir_all(&output)?;
    let half: Vec<(String, Tensor)> = Tensor::read_safetensors(&weights)?
        .into_iter()
        .map(|(k, t)| {
            let t = if t.is_floating_point() {
                t.to_kind(Kind::Half)
            } else {
                t
            };
            (k, t)
        })
        .collect();
    Tensor::write_safetensors(&half, output.join(WEIGHTS_FILE))?;
    std::fs::copy(&cfg, output.join(CONFIG_FILE))?;
    let train_config = input.join(priboot_model::run::TRAIN_CONFIG_FILE);
    if train_config.is_file() {
        std::fs::copy(
            &train_config,
            output.join(priboot_model::run::TRAIN_CONFIG_FILE),
        )?;
    }

    let a = Model::load(&input, Device::Cpu)?;
    let b = Model::load(&output, Device::Cpu)?;
    let c = a.config();
    priboot_model::tch::manual_seed(0);
    let image = Tensor::randn(
        [4, c.in_channels, c.crop_size, c.crop_size],
        (Kind::Float, Device::Cpu),
    );
    let vm = Tensor::randn([4, c.measurements], (Kind::Float, Device::Cpu));
    let pa = a.predict(&image, &vm)?;
    let pb = b.predict(&image, &vm)?;
    let dw = (&pa.waypoints - &pb.waypoints)
        .abs()
        .max()
        .double_value(&[]);
    let scale = pa.waypoints.abs().max().double_value(&[]);
    let bytes = std::fs::metadata(output.join(WEIGHTS_FILE))?.len();
    println!(
        "{}: {bytes} bytes; float16 vs float32 waypoints: max |diff| {dw:.5} m (max |waypoint| {scale:.3} m)",
        output.join(WEIGHTS_FILE).display()
    );
    Ok(())
}
