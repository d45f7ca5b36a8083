//! `kessler train-campaign`: the learned campaign planner (SPEC §10), a `pointer` policy over
//! campaign features fitted by behaviour cloning to an expert campaign planner on the train
//! split (kessler-learn's [`kessler_learn::campaign`]).

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use kessler_learn::WarmProgress;
use kessler_learn::campaign::{CampaignTraining, train_campaign_policy};

use crate::catalog_source::CatalogArgs;
use crate::mission_args::MissionArgs;

#[derive(Args, Debug)]
pub struct TrainCampaignArgs {
    /// Train on this catalog's train split [default: the built-in real Iridium 33 and Cosmos
    /// 2251 files, alternately].
    #[command(flatten)]
    pub catalog: CatalogArgs,
    /// The expert imitated (a campaign planner spec).
    #[arg(long, default_value = "beam[width=16]")]
    pub expert: String,
    /// Training scenarios the expert plans.
    #[arg(long, default_value_t = 200)]
    pub scenarios: usize,
    /// Candidates per scenario.
    #[arg(long, default_value_t = 50)]
    pub objects: usize,
    /// Passes over the demonstrations.
    #[arg(long, default_value_t = 60)]
    pub epochs: usize,
    #[arg(long, default_value_t = 1e-3)]
    pub learning_rate: f64,
    #[arg(long, default_value_t = 64)]
    pub batch_size: usize,
    /// Hidden widths of the pointer's MLPs, comma-separated.
    #[arg(long, default_value = "64,64")]
    pub hidden: String,
    /// Seed of the scenario draws and of the network.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    #[command(flatten)]
    pub mission: MissionArgs,
    /// Policy file to write (JSON).
    #[arg(long)]
    pub out: PathBuf,
    /// Replace --out if it exists.
    #[arg(long)]
    pub force: bool,
}

pub fn run(args: &TrainCampaignArgs) -> Result<()> {
    // Inputs are never outputs, with --force or without.
    let inputs: Vec<&std::path::Path> = args.catalog.catalog.iter().map(|p| p.as_path()).collect();
    kessler_io::check_output(&args.out, args.force, &inputs)?;
    let hidden = args
        .hidden
        .split(',')
        .map(|h| {
            h.trim()
                .parse::<usize>()
                .map_err(|_| anyhow::anyhow!("--hidden: {h:?} is not a width"))
        })
        .collect::<Result<Vec<_>>>()?;
    let mission = args.mission.mission_or_default()?;
    if mission.objective.visits_all() {
        anyhow::bail!(
            "--mission {}: train-campaign trains a campaign policy; give max-visits or \
             max-weight (a tour policy is `kessler train`'s)",
            mission.objective
        );
    }
    let catalogs = crate::catalog_source::campaign_catalogs(&args.catalog)?;
    let opts = CampaignTraining {
        expert: args.expert.clone(),
        scenarios: args.scenarios,
        objects: args.objects,
        epochs: args.epochs,
        learning_rate: args.learning_rate,
        batch_size: args.batch_size,
        hidden,
        seed: args.seed,
    };
    let bar = ProgressBar::new(args.scenarios as u64);
    bar.set_style(
        ProgressStyle::with_template("{msg} {bar:32} {pos}/{len}, ETA {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let (file, report) = train_campaign_policy(&catalogs, mission, &opts, &|p| match p {
        WarmProgress::Expert { done, total } => {
            bar.set_message("expert plans");
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        }
        WarmProgress::Epoch { done, total } => {
            bar.set_message("fitting epochs");
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        }
    })?;
    bar.finish_and_clear();
    kessler_io::write_atomic(&args.out, file.to_json().as_bytes())?;
    eprintln!(
        "wrote {}: {} demonstrations from {} expert campaigns ({:.2} visits each), agreement \
         with the expert {:.1} %, {:.0} s",
        args.out.display(),
        report.demonstrations,
        args.scenarios,
        report.expert_mean_visits,
        100.0 * report.agreement,
        report.wall_time_s
    );
    Ok(())
}
