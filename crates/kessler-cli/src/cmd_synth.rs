//! `kessler catalog synth`: writes a synthetic debris catalog (NASA Standard Breakup Model) as
//! an ordinary TLE file, from a built-in event, a JSON event file, or parents given on the
//! command line.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::Args;
use kessler_orbits::time::parse_utc;
use kessler_orbits::{Catalog, LoadOptions};
use kessler_synth::cloud::{DEFAULT_FIRST_NORAD, ParentSelection, SynthOptions};
use kessler_synth::events::{BreakupEvent, builtin_event, event_from_specs};
use kessler_synth::propagate::ExponentialAtmosphere;

/// Arguments of `kessler catalog synth`.
#[derive(Args, Debug)]
pub struct SynthArgs {
    /// Built-in breakup event (default when neither --event-file nor --parent is given).
    #[arg(long, value_name = "NAME", conflicts_with_all = ["event_file", "parent"])]
    pub event: Option<String>,

    /// Breakup event as a JSON file (parents with orbits and masses; see docs/synthetic-data.md).
    #[arg(long, value_name = "FILE.json", conflicts_with = "parent")]
    pub event_file: Option<PathBuf>,

    /// A parent body as key=value pairs, e.g.
    /// "name=SAT,mass-kg=500,alt-km=800,inc-deg=98,raan-deg=10" (keys: name, mass-kg, alt-km or
    /// a-km, inc-deg, raan-deg, ecc, argp-deg, ma-deg, class=spacecraft|rocket-body, key, norad,
    /// intl). Once for an explosion, twice for a collision.
    #[arg(long, value_name = "SPEC")]
    pub parent: Vec<String>,

    /// Instant of the breakup for --parent (ISO 8601 UTC).
    #[arg(long, value_name = "ISO", requires = "parent")]
    pub breakup_epoch: Option<String>,

    /// Impact speed of a two-parent collision given with --parent, km/s.
    #[arg(long, value_name = "KM_S", requires = "parent")]
    pub impact_velocity_km_s: Option<f64>,

    /// SBM explosion scaling factor S of a one-parent explosion given with --parent (default 1).
    #[arg(long, value_name = "S", requires = "parent")]
    pub explosion_scale: Option<f64>,

    /// Epoch of the written element sets (ISO 8601 UTC); must not precede the breakup.
    #[arg(long, value_name = "ISO", default_value = kessler_synth::DEFAULT_EPOCH)]
    pub epoch: String,

    /// Seed of every random draw: the same seed gives the same catalog.
    #[arg(long, default_value_t = kessler_synth::DEFAULT_SEED)]
    pub seed: u64,

    /// Output TLE file (3-line format).
    #[arg(long, value_name = "FILE.tle")]
    pub out: PathBuf,
    /// Replace the output if it exists (an input is never replaced).
    #[arg(long)]
    pub force: bool,

    /// Smallest fragment characteristic length, m.
    #[arg(long, value_name = "M", default_value_t = kessler_synth::DEFAULT_MIN_SIZE_M)]
    pub min_size_m: f64,

    /// Whose fragments to write: for the built-in event iridium, cosmos or both (default
    /// iridium); for other events a comma-separated list of parent keys, or all (default all).
    #[arg(long, value_name = "WHICH")]
    pub parents: Option<String>,

    /// First catalog number of the fragments (alpha-5 is used above 99999).
    #[arg(long, value_name = "N", default_value_t = DEFAULT_FIRST_NORAD)]
    pub first_norad: u32,

    /// Multiplies the atmospheric density (1 = the model's mean solar activity).
    #[arg(long, value_name = "FACTOR", default_value_t = 1.0)]
    pub density_scale: f64,
}

/// The event the arguments describe.
fn event_of(args: &SynthArgs) -> Result<(BreakupEvent, bool)> {
    if let Some(path) = &args.event_file {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read event file {}", path.display()))?;
        let event = BreakupEvent::from_json(&text)
            .with_context(|| format!("event file {}", path.display()))?;
        return Ok((event, false));
    }
    if !args.parent.is_empty() {
        let Some(epoch) = &args.breakup_epoch else {
            bail!("--parent needs --breakup-epoch (the instant of the breakup)");
        };
        let specs: Vec<&str> = args.parent.iter().map(String::as_str).collect();
        let event = event_from_specs(
            "command-line",
            epoch,
            &specs,
            args.impact_velocity_km_s,
            args.explosion_scale,
        )?;
        return Ok((event, false));
    }
    let name = args
        .event
        .as_deref()
        .unwrap_or(kessler_synth::DEFAULT_EVENT);
    Ok((builtin_event(name)?, name == kessler_synth::DEFAULT_EVENT))
}

/// Parent selection: `both`/`all` or a list of keys; the built-in Iridium–Cosmos event
/// defaults to Iridium 33 alone (the built-in dataset), others to all parents.
fn selection_of(args: &SynthArgs, is_iridium_cosmos: bool) -> ParentSelection {
    let default = if is_iridium_cosmos {
        kessler_synth::DEFAULT_PARENT
    } else {
        "all"
    };
    let which = args.parents.as_deref().unwrap_or(default).trim();
    match which {
        "all" | "both" => ParentSelection::All,
        list => ParentSelection::Keys(
            list.split(',')
                .map(|k| k.trim().to_string())
                .filter(|k| !k.is_empty())
                .collect(),
        ),
    }
}

/// Runs `kessler catalog synth`.
pub fn run(args: &SynthArgs) -> Result<()> {
    let (event, is_iridium_cosmos) = event_of(args)?;
    let epoch = parse_utc(&args.epoch).context("--epoch")?;
    if !(args.min_size_m.is_finite() && args.min_size_m > 0.0) {
        bail!(
            "--min-size-m must be a positive number of metres, got {}",
            args.min_size_m
        );
    }
    // Arguments checked: now, before the work, the output.
    let inputs: Vec<&std::path::Path> = args.event_file.iter().map(|p| p.as_path()).collect();
    kessler_io::check_output(&args.out, args.force, &inputs)?;
    let mut options = SynthOptions::new(epoch);
    options.seed = args.seed;
    options.min_characteristic_length_m = args.min_size_m;
    options.parents = selection_of(args, is_iridium_cosmos);
    options.first_norad = args.first_norad;
    options.atmosphere = ExponentialAtmosphere {
        density_scale: args.density_scale,
    };
    let cloud = kessler_synth::synthesize(&event, &options)
        .with_context(|| format!("cannot synthesize event {}", event.id))?;
    if cloud.objects.is_empty() {
        bail!(
            "no fragment of the selected parents is still in orbit at {}; nothing written",
            args.epoch
        );
    }
    let text = cloud.to_tle_text();
    // The writer range-checks every field; loading back is the end-to-end guarantee.
    Catalog::from_text(&text, "synthetic catalog", LoadOptions::default())
        .context("internal error: the synthetic catalog does not load back")?;
    crate::output::write_atomic_str(&args.out, &text)?;
    println!("{}", cloud.description());
    for p in cloud.parents.iter().filter(|p| p.selected) {
        println!(
            "  {}: {} fragments drawn, {} in orbit, {} re-entered, {} escaped, {} removed for mass balance",
            p.name, p.generated, p.in_orbit, p.reentered, p.escaped, p.removed_for_mass
        );
    }
    println!(
        "wrote {} ({} objects)",
        args.out.display(),
        cloud.objects.len()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser, Debug)]
    struct Cli {
        #[command(flatten)]
        synth: SynthArgs,
    }

    fn parse(args: &[&str]) -> Result<SynthArgs, clap::Error> {
        Cli::try_parse_from(std::iter::once("synth").chain(args.iter().copied())).map(|c| c.synth)
    }

    #[test]
    fn builtin_event_writes_a_loadable_catalog() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("iridium.tle");
        let out_s = out.to_str().unwrap();
        let args = parse(&[
            "--event",
            "iridium-cosmos-2009",
            "--epoch",
            "2023-11-23T00:00:00Z",
            "--seed",
            "1",
            "--out",
            out_s,
        ])
        .unwrap();
        run(&args).unwrap();
        let text = std::fs::read_to_string(&out).unwrap();
        assert_eq!(text, kessler_synth::default_catalog_text());
        let c = Catalog::load(&out, LoadOptions::default()).unwrap();
        assert!(c.objects.len() > 50);
    }

    #[test]
    fn generic_form_and_bad_input() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("x.tle");
        let out_s = out.to_str().unwrap();
        let args = parse(&[
            "--parent",
            "name=TEST R/B,mass-kg=1000,alt-km=850,inc-deg=98.7,class=rocket-body",
            "--breakup-epoch",
            "2020-01-01",
            "--epoch",
            "2021-01-01",
            "--out",
            out_s,
        ])
        .unwrap();
        run(&args).unwrap();
        assert!(
            Catalog::load(&out, LoadOptions::default())
                .unwrap()
                .objects
                .len()
                > 10
        );

        // missing breakup epoch, bad epoch, unknown event, unknown parent key: errors, no panic
        let no_epoch = parse(&[
            "--parent",
            "name=A,mass-kg=1,alt-km=800,inc-deg=1",
            "--out",
            out_s,
        ])
        .unwrap();
        assert!(run(&no_epoch).is_err());
        let bad_epoch = parse(&["--epoch", "soon", "--out", out_s]).unwrap();
        assert!(run(&bad_epoch).is_err());
        let unknown = parse(&["--event", "fengyun-2007", "--out", out_s]).unwrap();
        assert!(format!("{:#}", run(&unknown).unwrap_err()).contains("iridium-cosmos-2009"));
        let bad_parent = parse(&["--parents", "fengyun", "--out", out_s]).unwrap();
        assert!(run(&bad_parent).is_err());
        let bad_size = parse(&["--min-size-m=-1", "--out", out_s]).unwrap();
        assert!(run(&bad_size).is_err());
        assert!(
            parse(&[
                "--event",
                "iridium-cosmos-2009",
                "--parent",
                "name=A",
                "--out",
                out_s
            ])
            .is_err()
        );
    }
}
