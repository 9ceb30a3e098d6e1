//! `priboot train`: trains the PRIBOOT network on driving logs (the dataset crate's loader)
//! with `priboot-model`'s training loop. Needs the `torch` build.
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct TrainArgs {
    /// Driving logs: .pdl files or folders of them (repeatable)
    #[arg(long, required = true)]
    pub data: Vec<PathBuf>,
    /// Training config JSON (`TrainRunConfig`: model, epochs, batch_size, lr, ...); missing
    /// fields take the original recipe's defaults
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Run folder: checkpoints (last/, best/), curves.csv/png, the configs
    #[arg(short, long)]
    pub output: PathBuf,
    /// Continue the run in --output from its last checkpoint
    #[arg(long)]
    pub resume: bool,
    /// cpu, cuda, cuda:N or auto
    #[arg(long, default_value = "cpu")]
    pub device: String,
    /// Override the config's epochs
    #[arg(long)]
    pub epochs: Option<u64>,
    /// Folder with the logs' <Town>.xodr maps (default: maps/ beside the first --data)
    #[arg(long)]
    pub maps: Option<PathBuf>,
    /// Fraction of the logs (by route) held out for validation
    #[arg(long, default_value_t = 0.1, conflicts_with = "val_routes")]
    pub val_fraction: f64,
    /// Validation routes by route id or log file stem, comma-separated
    #[arg(long, value_delimiter = ',')]
    pub val_routes: Option<Vec<String>>,
    /// Train without pose augmentation (the "w/o aug" ablation)
    #[arg(long)]
    pub no_augment: bool,
    /// libtorch intra-op threads
    #[arg(long, default_value_t = 2)]
    pub threads: i32,
    /// Loader worker threads (BEV drawing)
    #[arg(long, default_value_t = 2)]
    pub loader_threads: usize,
    /// No progress bar
    #[arg(long)]
    pub quiet: bool,
}

#[cfg(not(feature = "torch"))]
pub fn run(_args: TrainArgs) -> anyhow::Result<()> {
    anyhow::bail!(
        "this priboot was built without the `torch` feature; run `source <(scripts/setup_torch.sh --env)` \
         and build with `cargo build -p priboot-cli --features torch`"
    )
}

#[cfg(feature = "torch")]
pub fn run(args: TrainArgs) -> anyhow::Result<()> {
    with_torch::run(args)
}

#[cfg(feature = "torch")]
mod with_torch {
    use super::TrainArgs;
    use anyhow::{bail, Context};
    use priboot_dataset::{
        BevInput, Dataset, Epoch, Loader, LoaderConfig, Maps, OpenOptions, Split,
    };
    use priboot_model::batch::{BatchSource, HostBatch};
    use priboot_model::{parse_device, train_run, ModelError, RunOptions, TrainRunConfig};
    use std::path::{Path, PathBuf};

    /// The dataset loader as the model crate's batch source.
    struct LoaderSource {
        loader: Loader,
        epoch: Option<Epoch>,
    }

    impl BatchSource for LoaderSource {
        fn reset(&mut self, epoch: u64) {
            self.epoch = Some(self.loader.epoch(epoch));
        }
        fn next_batch(&mut self) -> priboot_model::Result<Option<HostBatch>> {
            let Some(e) = self.epoch.as_mut() else {
                return Ok(None);
            };
            match e.next() {
                None => Ok(None),
                Some(Err(err)) => Err(ModelError::Data(err.to_string())),
                // Moved, not copied: a batch of 256 RGB inputs is 150 MB.
                Some(Ok(b)) => Ok(Some(HostBatch {
                    len: b.len,
                    channels: b.channels,
                    size: b.size,
                    images: b.images,
                    measurements: b.measurements,
                    waypoints: b.waypoints,
                    speed: b.speed,
                })),
            }
        }
        fn len_hint(&self) -> Option<usize> {
            Some(self.loader.dataset().len())
        }
    }

    fn default_maps(first: &Path) -> Option<PathBuf> {
        let dir = if first.is_dir() {
            first
        } else {
            first.parent()?
        };
        let d = dir.parent()?.join("maps");
        d.is_dir().then_some(d)
    }

    pub fn run(a: TrainArgs) -> anyhow::Result<()> {
        if a.threads < 1 {
            bail!("--threads must be at least 1");
        }
        priboot_model::set_threads(a.threads);
        let device = parse_device(&a.device)?;
        let mut cfg = match &a.config {
            Some(p) => TrainRunConfig::from_json_file(p)?,
            None => TrainRunConfig::default(),
        };
        if let Some(e) = a.epochs {
            cfg.epochs = e;
        }
        cfg.validate()?;
        let masks = cfg.model.in_channels == 14;
        if !masks && cfg.model.in_channels != 3 {
            bail!(
                "the dataset gives 3 (RGB) or 14 (masks) channels; the config asks for {}",
                cfg.model.in_channels
            );
        }
        let maps = match a.maps.clone().or_else(|| default_maps(&a.data[0])) {
            Some(m) => m,
            None => bail!(
                "no maps/ folder beside {}: give --maps DIR",
                a.data[0].display()
            ),
        };
        let all = Dataset::open_with(&a.data, &OpenOptions::default())?;
        if all.is_empty() {
            bail!("no samples in {:?}", a.data);
        }
        let split = match &a.val_routes {
            Some(v) => Split::Routes {
                val: v.clone(),
                train: None,
            },
            None => Split::Fraction {
                val_fraction: a.val_fraction,
                seed: cfg.seed,
            },
        };
        let (train, val) = all.split(&split)?;
        if train.is_empty() || val.is_empty() {
            bail!(
                "the split leaves {} training and {} validation samples; both must be non-empty",
                train.len(),
                val.len()
            );
        }
        // The data side of the run, saved beside the training config; a resume must match.
        let data = serde_json::json!({
            "logs": a.data,
            "maps": maps,
            "val_fraction": a.val_fraction,
            "val_routes": a.val_routes,
            "augment": !a.no_augment,
            "masks": masks,
            "seed": cfg.seed,
            "train_samples": train.len(),
            "val_samples": val.len(),
        });
        let data_path = a.output.join("data_config.json");
        if a.resume {
            let text = std::fs::read_to_string(&data_path)
                .with_context(|| format!("{}: cannot resume", data_path.display()))?;
            let saved: serde_json::Value =
                serde_json::from_str(&text).with_context(|| data_path.display().to_string())?;
            if saved != data {
                bail!(
                    "{}: the data differs from the run's (saved {saved}, now {data})",
                    data_path.display()
                );
            }
        }
        let input = if masks {
            BevInput::Masks
        } else {
            BevInput::Rgb
        };
        let mut maps_cache = Maps::from_dir(&maps);
        let loader_cfg = LoaderConfig {
            threads: a.loader_threads.max(1),
            seed: cfg.seed,
            augment: !a.no_augment,
            input,
            ..LoaderConfig::new(cfg.batch_size)
        };
        let train_loader = Loader::new(&train, &mut maps_cache, loader_cfg)?;
        let val_loader = Loader::new(
            &val,
            &mut maps_cache,
            LoaderConfig {
                input,
                threads: a.loader_threads.max(1),
                ..LoaderConfig::validation(cfg.batch_size)
            },
        )?;
        std::fs::create_dir_all(&a.output).with_context(|| a.output.display().to_string())?;
        if !a.resume && a.output.join("last").join("state.json").exists() {
            bail!(
                "{} already holds a run: pass --resume or choose another -o",
                a.output.display()
            );
        }
        std::fs::write(&data_path, serde_json::to_string_pretty(&data)? + "\n")
            .with_context(|| data_path.display().to_string())?;
        eprintln!(
            "training {} on {} samples ({} validation), {} epochs max, batch {}, device {:?}",
            cfg.model.backbone.name(),
            train.len(),
            val.len(),
            cfg.epochs,
            cfg.batch_size,
            device
        );
        let summary = train_run(
            &cfg,
            LoaderSource {
                loader: train_loader,
                epoch: None,
            },
            LoaderSource {
                loader: val_loader,
                epoch: None,
            },
            &a.output,
            &RunOptions {
                device,
                resume: a.resume,
                progress: !a.quiet,
            },
        )?;
        let s = &summary.state;
        println!(
            "{} epochs ({}), best validation loss {:.5} at epoch {}; checkpoints in {}",
            s.epochs_done,
            if s.stopped_early {
                "stopped early"
            } else {
                "all done"
            },
            s.best_val_loss.unwrap_or(f64::NAN),
            s.best_epoch.unwrap_or(0),
            a.output.display()
        );
        Ok(())
    }
}
