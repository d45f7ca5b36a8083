//! `kessler train-guide`: the learned leg guides of `ppo` and `ppo-search` (leg time for
//! tours, leg Δv for campaigns)
//! ([`kessler_learn::guide_train`]): exact legs of random pairs of the train split, then a
//! regression fit, in an output directory with its logs, checkpoint and `--resume`.

use std::path::PathBuf;

use anyhow::{Result, anyhow};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use kessler_learn::guide_train::{GUIDE_FILE, GuideProgress, GuideSpec, train_guide};
use kessler_orbits::Catalog;
use kessler_planners::scenario::sampling::DEFAULT_SPLIT_SEED;

use crate::catalog_source::{LoadArgs, load_catalog_or_builtin};
use crate::model_args::ModelArgs;

#[derive(Args, Debug)]
pub struct TrainGuideArgs {
    /// Training catalogue (repeat for several: scenarios alternate between them) [default:
    /// the built-in synthetic cloud].
    #[arg(long)]
    pub catalog: Vec<PathBuf>,
    #[command(flatten)]
    pub load: LoadArgs,
    /// Split the pairs are drawn from: train, test or eval.
    #[arg(long, default_value = "train")]
    pub split: String,
    /// Seed of the 70/15/15 object split.
    #[arg(long, default_value_t = DEFAULT_SPLIT_SEED)]
    pub split_seed: u64,
    #[command(flatten)]
    pub model: ModelArgs,
    /// Labelled pairs (exact legs) to compute.
    #[arg(long, default_value_t = GuideSpec::default().pairs)]
    pub pairs: usize,
    /// Pairs drawn from each scenario of 10 objects.
    #[arg(long, default_value_t = GuideSpec::default().pairs_per_scenario)]
    pub pairs_per_scenario: usize,
    /// Ready times are uniform in [0, this] after a scenario's start, s.
    #[arg(long, default_value_t = GuideSpec::default().horizon_s)]
    pub horizon_s: f64,
    /// Share of pairs that start on the parking orbit (a tour's first leg).
    #[arg(long, default_value_t = GuideSpec::default().parking_fraction)]
    pub parking_fraction: f64,
    /// Hidden layer widths, comma-separated.
    #[arg(long, default_value = "32,32")]
    pub hidden: String,
    /// Passes over the pairs (a resumed run may raise it).
    #[arg(long, default_value_t = GuideSpec::default().epochs)]
    pub epochs: usize,
    #[arg(long, default_value_t = GuideSpec::default().batch_size)]
    pub batch_size: usize,
    #[arg(long, default_value_t = GuideSpec::default().learning_rate)]
    pub learning_rate: f64,
    /// Share of the scenarios held out to measure the estimate.
    #[arg(long, default_value_t = GuideSpec::default().validation_fraction)]
    pub validation_fraction: f64,
    /// What the guide estimates: leg-time (tours' searches) or leg-dv (campaigns').
    #[arg(long, default_value = "leg-time")]
    pub estimates: String,
    /// leg-dv: labels are clamped to this, km/s (a search ranks legs within a budget).
    #[arg(long, default_value_t = GuideSpec::default().max_dv_km_s)]
    pub max_dv_km_s: f64,
    /// leg-time: the network's output unit, s (about a typical leg: 3000 for `paper`, a day
    /// window's 30000 for `phasing`).
    #[arg(long, default_value_t = GuideSpec::default().scale_s)]
    pub scale_s: f64,
    /// leg-dv: the network's output unit, km/s.
    #[arg(long, default_value_t = GuideSpec::default().scale_km_s)]
    pub scale_km_s: f64,
    /// Seed of the scenarios, pairs, weights and minibatches.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Output directory (the guide is DIR/guide.json).
    #[arg(long)]
    pub out: PathBuf,
    /// Continue the run in --out (its pairs and epochs done are kept).
    #[arg(long)]
    pub resume: bool,
}

pub fn run(args: &TrainGuideArgs) -> Result<()> {
    let hidden = crate::cmd_train::parse_hidden(&args.hidden)?;
    let model = args.model.spec()?;
    check_catalogs_outside_out(args)?;
    let (names, catalogs) = load_catalogs(args)?;
    let spec = GuideSpec {
        catalogs: names,
        split: args.split.clone(),
        split_seed: args.split_seed,
        model,
        pairs: args.pairs,
        pairs_per_scenario: args.pairs_per_scenario,
        horizon_s: args.horizon_s,
        parking_fraction: args.parking_fraction,
        hidden,
        epochs: args.epochs,
        batch_size: args.batch_size,
        learning_rate: args.learning_rate,
        validation_fraction: args.validation_fraction,
        estimates: args.estimates.clone(),
        max_dv_km_s: args.max_dv_km_s,
        scale_s: args.scale_s,
        scale_km_s: args.scale_km_s,
        seed: args.seed,
        ..GuideSpec::default()
    };
    spec.validate()?;
    let unit = spec.estimate()?.unit();
    let bar = ProgressBar::new(spec.scenarios() as u64);
    bar.set_style(
        ProgressStyle::with_template("{msg} {bar:32} {pos}/{len}, ETA {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let command: Vec<String> = std::env::args().collect();
    let outcome = train_guide(
        &args.out,
        spec,
        &catalogs,
        args.resume,
        &command.join(" "),
        &|p| show_progress(&bar, unit, args.validation_fraction, p),
    )?;
    bar.finish_and_clear();
    eprintln!(
        "wrote {}: {} pairs, {} {} error {:.3} {unit} mean, {:.3} {unit} rms, {:.0} s{}",
        args.out.join(GUIDE_FILE).display(),
        outcome.pairs,
        error_kind(args.validation_fraction),
        args.estimates,
        outcome.validation_mae,
        outcome.validation_rmse,
        outcome.wall_time_s,
        if outcome.resumed { " (resumed)" } else { "" }
    );
    Ok(())
}

/// Inputs are never outputs: no catalogue may sit where the run writes.
fn check_catalogs_outside_out(args: &TrainGuideArgs) -> Result<()> {
    for c in &args.catalog {
        if let (Ok(c), Ok(out)) = (c.canonicalize(), args.out.canonicalize())
            && (c == out || c.parent() == Some(out.as_path()))
        {
            return Err(anyhow!(
                "--catalog {} is inside --out {}: the run writes there; choose another output directory",
                c.display(),
                out.display()
            ));
        }
    }
    Ok(())
}

/// The training catalogues with the names the run records: those given, else the built-in.
fn load_catalogs(args: &TrainGuideArgs) -> Result<(Vec<String>, Vec<Catalog>)> {
    if args.catalog.is_empty() {
        let c = load_catalog_or_builtin(None, args.load.options())?;
        return Ok((vec!["built-in".to_string()], vec![c]));
    }
    let mut catalogs = Vec::new();
    for path in &args.catalog {
        catalogs.push(load_catalog_or_builtin(Some(path), args.load.options())?);
    }
    let names = args
        .catalog
        .iter()
        .map(|p| p.display().to_string())
        .collect();
    Ok((names, catalogs))
}

/// The progress bar's message, length and position for a step of the run.
fn show_progress(bar: &ProgressBar, unit: &str, validation_fraction: f64, p: GuideProgress) {
    match p {
        GuideProgress::Pairs { done, total } => {
            bar.set_message("exact legs (scenarios)");
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        }
        GuideProgress::Epoch { done, total, row } => {
            let msg = match row {
                Some(r) => format!(
                    "fitting: {} error {:.3} {unit} mean, {:.3} {unit} rms; epochs",
                    error_kind(validation_fraction),
                    r.validation_mae,
                    r.validation_rmse
                ),
                None => "fitting: epochs".into(),
            };
            bar.set_message(msg);
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        }
    }
}

/// What the reported error is measured on: the held-out scenarios, or (none held out) the
/// training ones.
fn error_kind(validation_fraction: f64) -> &'static str {
    if validation_fraction > 0.0 {
        "held-out"
    } else {
        "training"
    }
}
