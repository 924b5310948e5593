//! `hvcmm`: the command line. With no subcommand it runs the application on the bundled
//! sample part; subcommands do the headless work.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};

use hvcmm::geometry::load::load_mesh;
use hvcmm::geometry::Units;
use hvcmm::replay::runner::{replay_to_dir, ReplayReport};

/// HVCMM — plan CMM inspection paths by touching the part with a haptic stylus.
#[derive(Parser)]
#[command(name = "hvcmm", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Print a part file's triangles, bounding box, units and warnings.
    Info {
        part: PathBuf,
        /// Unit of the file's coordinates: mm, cm, m or in.
        #[arg(long, default_value = "mm")]
        units: Units,
    },
    /// Replay a scripted stylus trajectory through the servo; writes plan.ron,
    /// program.dmi and trace.csv into the output folder.
    Replay {
        script: PathBuf,
        #[arg(long)]
        out: PathBuf,
    },
    /// Time the servo's queries against a part (issue 6's shapes); prints JSON.
    Bench {
        part: PathBuf,
        /// Tip-centre positions at 1 kHz, header `x,y,z`.
        #[arg(long)]
        points: PathBuf,
        /// Shaft sweeps, header `x0,y0,z0,x1,y1,z1`.
        #[arg(long)]
        segments: Option<PathBuf>,
        /// Also write the JSON here.
        #[arg(long)]
        json: Option<PathBuf>,
        #[arg(long, default_value = "mm")]
        units: Units,
    },
    /// Write points.csv (a sliding 1 kHz trajectory) and segments.csv for `hvcmm bench`.
    BenchInputs {
        part: PathBuf,
        #[arg(long)]
        out: PathBuf,
        #[arg(long, default_value_t = 20_000)]
        points: usize,
        #[arg(long, default_value_t = 100)]
        segments: usize,
        #[arg(long, default_value = "mm")]
        units: Units,
    },
    /// Write the standard benchmark parts (binary STL) and their inputs into a folder.
    BenchParts {
        #[arg(long)]
        out: PathBuf,
        #[arg(long, default_value_t = 20_000)]
        points: usize,
        #[arg(long, default_value_t = 100)]
        segments: usize,
    },
    /// Export a saved plan as a DMIS program.
    Export {
        plan: PathBuf,
        #[arg(long)]
        dmis: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        None => run_demo(),
        Some(Command::Info { part, units }) => {
            let loaded = load_mesh(&part, units)?;
            print!("{}", loaded.summary(&part));
            Ok(())
        }
        Some(Command::Replay { script, out }) => {
            let report = replay_to_dir(&script, &out)?;
            print_report(&report, &out);
            Ok(())
        }
        Some(Command::Bench {
            part,
            points,
            segments,
            json,
            units,
        }) => hvcmm::bench::cli_bench(
            hvcmm::bench::BenchConfig {
                part,
                points,
                segments,
                units,
            },
            json.as_deref(),
        ),
        Some(Command::BenchInputs {
            part,
            out,
            points,
            segments,
            units,
        }) => hvcmm::bench::cli_inputs(&part, units, &out, points, segments),
        Some(Command::BenchParts {
            out,
            points,
            segments,
        }) => hvcmm::bench::cli_parts(&out, points, segments),
        Some(Command::Export { plan, dmis }) => {
            let p = hvcmm::project::load_plan(&plan)?;
            let text = hvcmm::dmis::write_program(&p);
            hvcmm::project::write_atomic(&dmis, text.as_bytes())
                .with_context(|| format!("{}: cannot write", dmis.display()))?;
            println!(
                "wrote {} ({} measuring points)",
                dmis.display(),
                p.points.len()
            );
            Ok(())
        }
    }
}

/// The application on the bundled sample part. The window comes with the GUI; until then
/// this replays the bundled demo session headless and shows what it produced.
fn run_demo() -> Result<()> {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/demo_session.ron");
    let out = PathBuf::from("hvcmm-out");
    println!(
        "HVCMM: bundled sample part, demo session {}",
        script.display()
    );
    let report = replay_to_dir(&script, &out)?;
    print_report(&report, &out);
    println!("(the interactive window is not built yet: see README, 'Status')");
    Ok(())
}

fn print_report(r: &ReplayReport, out: &Path) {
    for w in &r.warnings {
        println!("part warning: {w}");
    }
    for c in &r.collisions {
        println!("{c}");
    }
    for c in &r.refusals {
        println!("{c}");
    }
    println!(
        "{} ticks ({:.3} s at 1 kHz), {} measuring points, peak force {:.3} N",
        r.ticks,
        r.ticks as f64 / 1000.0,
        r.captured,
        r.max_force
    );
    println!(
        "wrote {0}/plan.ron, {0}/program.dmi, {0}/trace.csv",
        out.display()
    );
}
