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
    /// The part or plan the window opens (default: the bundled sample part).
    #[arg(long)]
    open: Option<PathBuf>,
    /// Close the window after this many frames (tests, screenshots).
    #[arg(long)]
    exit_after_frames: Option<u64>,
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
    /// The headless demo: replays the bundled demo session into ./hvcmm-out.
    Demo,
    /// Render a plan or a part offscreen into a PNG.
    Render {
        input: PathBuf,
        #[arg(long)]
        out: PathBuf,
        /// front, top, side or iso.
        #[arg(long, default_value = "iso")]
        view: hvcmm::render::ViewPreset,
        /// WIDTHxHEIGHT in pixels.
        #[arg(long, default_value = "1280x800", value_parser = hvcmm::render::shot::parse_size)]
        size: [u32; 2],
        /// Smooth shading (default flat, which suits CAD parts' sharp edges).
        #[arg(long)]
        smooth: bool,
        /// Check the path first (swept, whole assembly) to colour it by status.
        #[arg(long)]
        check: bool,
        /// Time this many more frames and print the median.
        #[arg(long, default_value_t = 0)]
        repeat: usize,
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
        None => hvcmm::app::window::run_window(hvcmm::app::window::WindowOptions {
            open: cli
                .open
                .unwrap_or_else(hvcmm::app::session::sample_part_path),
            exit_after_frames: cli.exit_after_frames,
            size: [1280, 800],
        }),
        Some(Command::Demo) => run_demo(),
        Some(Command::Render {
            input,
            out,
            view,
            size,
            smooth,
            check,
            repeat,
        }) => {
            use hvcmm::render::{shot, Shading};
            let opts = shot::ShotOptions {
                view,
                size,
                shading: if smooth {
                    Shading::Smooth
                } else {
                    Shading::Flat
                },
                check,
                repeat,
            };
            let r = shot::render_file(&input, &out, &opts)?;
            println!(
                "wrote {} ({}x{}, {} triangles, {}; first frame {:.1} ms, frame {:.1} ms)",
                out.display(),
                size[0],
                size[1],
                r.triangles,
                r.adapter,
                r.first_frame_ms,
                r.frame_ms
            );
            Ok(())
        }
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

/// `hvcmm demo`: replays the bundled demo session headless and shows what it produced.
fn run_demo() -> Result<()> {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/demo_session.ron");
    let out = PathBuf::from("hvcmm-out");
    println!(
        "HVCMM: bundled sample part, demo session {}",
        script.display()
    );
    let report = replay_to_dir(&script, &out)?;
    print_report(&report, &out);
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
