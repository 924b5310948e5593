//! `hvcmm`: the command line. With no subcommand it runs the application on the bundled
//! sample part; subcommands do the headless work.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Result;
use clap::{Parser, Subcommand};

use hvcmm::geometry::load::load_mesh_with;
use hvcmm::geometry::Units;
use hvcmm::ipp::cli as ipp_io;
use hvcmm::replay::runner::{replay_to_dir, replay_to_dir_with, ReplayReport};

/// `--profile FILE`: the device profile a file gives (over a Touch or its `base`).
fn load_profile(
    path: Option<&Path>,
) -> Result<Option<hvcmm::haptics::device_profile::DeviceProfile>> {
    Ok(match path {
        Some(p) => Some(hvcmm::device::profile_file::ProfileOverrides::load(p)?.apply(None)),
        None => None,
    })
}

/// HVCMM — plan CMM inspection paths by touching the part with a haptic stylus.
#[derive(Parser)]
#[command(name = "hvcmm", version, about)]
#[cfg_attr(not(feature = "gui"), allow(dead_code))]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// The part or plan the window opens (default: the bundled sample part).
    #[arg(long)]
    open: Option<PathBuf>,
    /// Close the window after this many frames (tests, screenshots).
    #[arg(long)]
    exit_after_frames: Option<u64>,
    /// Window size in pixels, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x800")]
    size: String,
    /// Print the window's button positions and status messages on stdout (for tests
    /// that drive the window with the mouse).
    #[arg(long)]
    report_ui: bool,
    /// Autosave interval, seconds (default 120).
    #[arg(long)]
    autosave_secs: Option<f64>,
    /// Time each frame's stages and print their medians when the window closes (also
    /// HVCMM_FRAME_STATS=1; `=gpu` waits for the GPU to time its drawing).
    #[arg(long)]
    frame_stats: bool,
    /// Show a run's measured deviations on the part (`hvcmm run --results OUT.json`):
    /// balls coloured by deviation (green ≤ 0.01 mm, yellow ≤ 0.05, red beyond) and
    /// arrows magnified 100×.
    #[arg(long)]
    results: Option<PathBuf>,
    /// The window's haptic device: mouse (the cursor moves a virtual stylus), openhaptics
    /// or dhd; it runs on the 1 kHz servo thread.
    #[cfg(feature = "gui")]
    #[arg(long, default_value = "mouse")]
    device: hvcmm::app::live_stylus::DeviceKind,
    /// The vendor library for --device openhaptics or dhd.
    #[arg(long)]
    lib: Option<PathBuf>,
    /// The window's device profile (RON; see device::profile_file): figures that replace
    /// the device's own.
    #[arg(long)]
    profile: Option<PathBuf>,
}

#[derive(Subcommand)]
enum Command {
    /// Print a part file's triangles, bounding box, units and warnings (STEP: faces by
    /// surface type).
    Info {
        part: PathBuf,
        /// Unit of the file's coordinates: mm, cm, m or in (a STEP file declares its own).
        #[arg(long, default_value = "mm")]
        units: Units,
        /// One JSON object instead of text.
        #[arg(long)]
        json: bool,
        /// With --json: list every STEP face with its surface's exact parameters.
        #[arg(long)]
        faces: bool,
        /// Chordal tolerance STEP faces are tessellated to, mm.
        #[arg(long, default_value_t = hvcmm::geometry::step::DEFAULT_TOLERANCE)]
        tolerance: f64,
    },
    /// Write a part's triangles (a STEP part's tessellation) as a binary STL.
    Convert {
        part: PathBuf,
        #[arg(long)]
        out: PathBuf,
        #[arg(long, default_value = "mm")]
        units: Units,
        /// Chordal tolerance STEP faces are tessellated to, mm.
        #[arg(long, default_value_t = hvcmm::geometry::step::DEFAULT_TOLERANCE)]
        tolerance: f64,
    },
    /// Replay a scripted stylus trajectory through the servo; writes plan.ron,
    /// program.dmi and trace.csv into the output folder.
    Replay {
        script: PathBuf,
        #[arg(long)]
        out: PathBuf,
        /// The haptic device's profile (RON; see device::profile_file); recorded in the plan.
        #[arg(long)]
        profile: Option<PathBuf>,
    },
    /// Replay presses on a block (NIST's I++ simple part) and print what the hand feels:
    /// passivity, axial stiffness, eq 10's speed law, styli, eq 1.
    HapticsFigures {
        part: PathBuf,
        /// The haptic device's profile (RON); default a Touch.
        #[arg(long)]
        profile: Option<PathBuf>,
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
        /// Run the tick pass this many times, each from a fresh servo.
        #[arg(long, default_value_t = 1)]
        repeat: usize,
        /// Stop after loading and building the part (only `load_s`, `build_s` and the
        /// memory are measured).
        #[arg(long)]
        load_only: bool,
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
    /// The headless demo: replays the bundled demo session into ./hvcmm-out.
    Demo,
    /// Open the window on a part for a number of frames and print frames per second, the
    /// median time of each stage of a frame, CPU time per thread and the part triangles
    /// drawn while the view moved and while it was still.
    #[cfg(feature = "gui")]
    WindowBench {
        part: PathBuf,
        #[arg(long, default_value_t = 100)]
        frames: u64,
        /// WIDTHxHEIGHT in pixels.
        #[arg(long, default_value = "1280x800", value_parser = hvcmm::render::shot::parse_size)]
        size: [u32; 2],
        /// Orbit the view 2° a frame (all but the last --still frames).
        #[arg(long)]
        orbit: bool,
        /// Frames drawn still at the end of an orbit.
        #[arg(long, default_value_t = 10)]
        still: u64,
        /// Wait for the GPU after the scene and after egui, to time their drawing.
        #[arg(long)]
        gpu_sync: bool,
    },
    /// Render a plan or a part offscreen into a PNG.
    #[cfg(feature = "gui")]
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
        /// Draw the measured deviations of a run's results (`hvcmm run --results`).
        #[arg(long)]
        results: Option<PathBuf>,
        /// Check the path first (swept, whole assembly) to colour it by status.
        #[arg(long)]
        check: bool,
        /// Time this many more frames and print the median.
        #[arg(long, default_value_t = 0)]
        repeat: usize,
    },
    /// Export a saved plan as a DMIS program and/or I++ command file: the whole run is
    /// checked on the plan's part first; refused unless clear or --force.
    Export {
        plan: PathBuf,
        #[arg(long, required_unless_present = "ipp")]
        dmis: Option<PathBuf>,
        /// Also (or only) write the plan as an I++ DME command file (.prg).
        #[arg(long)]
        ipp: Option<PathBuf>,
        /// Export even if a move of the run collides (the program lists the collisions).
        #[arg(long)]
        force: bool,
    },
    /// Swept-check the whole run of a saved plan (start, approaches, legs, end); exit
    /// status 1 if any move collides.
    Check {
        plan: PathBuf,
        /// Save the statuses back into the plan file.
        #[arg(long)]
        update: bool,
    },
    /// List the haptic device backends and which are available on this machine.
    Devices,
    /// Run the live servo on the bundled sample part and print its timing as JSON.
    DeviceCheck {
        /// scripted, mouse, openhaptics or dhd.
        #[arg(long)]
        device: String,
        /// The vendor library to load (openhaptics, dhd).
        #[arg(long)]
        lib: Option<PathBuf>,
        #[arg(long)]
        seconds: f64,
        /// A device profile (RON) whose figures replace the device's own.
        #[arg(long)]
        profile: Option<PathBuf>,
    },
    /// Import a DMIS program against its part: every PTMEAS becomes a measuring point.
    Import {
        program: PathBuf,
        #[arg(long)]
        part: PathBuf,
        /// Unit of the part file's coordinates: mm, cm, m or in.
        #[arg(long, default_value = "mm")]
        units: Units,
        #[arg(long)]
        out: PathBuf,
    },
    /// Orient the probe (fewest head orientations reaching every point) and order the
    /// points (shortest estimated run time over checked legs); the result is checked and
    /// stamped. Neither flag: both.
    Optimize {
        plan: PathBuf,
        #[arg(long)]
        out: PathBuf,
        #[arg(long)]
        orient: bool,
        #[arg(long)]
        order: bool,
        /// Conical tolerance of the orientation choice, degrees (PC-DMIS'
        /// ConicalTolerance): a point's tip is its ideal, or the nearest reachable, within it.
        #[arg(long, default_value_t = hvcmm::path::orient::DEFAULT_CONICAL_TOLERANCE_DEG)]
        cone: f64,
    },
    /// Run a saved plan on an I++ DME server (a CMM or `hvcmm ipp-server`).
    Run {
        plan: PathBuf,
        /// HOST[:PORT] of the I++ DME server (port 1294 when left out).
        #[arg(long)]
        ipp: String,
        /// Run even if a move of the run collides (a warning is printed first).
        #[arg(long)]
        force: bool,
        /// After the run, fit every feature, evaluate every tolerance and write the
        /// results as JSON here, with a readable report beside it (same name, .txt) and
        /// the DMIS output file with the actuals (.dmo).
        #[arg(long, value_name = "OUT.json")]
        results: Option<PathBuf>,
    },
    /// A virtual CMM answering I++ DME on TCP (loopback unless --bind says otherwise).
    IppServer {
        #[arg(long, default_value_t = hvcmm::ipp::DEFAULT_PORT)]
        port: u16,
        /// Address to listen on.
        #[arg(long, default_value = "127.0.0.1")]
        bind: std::net::IpAddr,
        /// The part PtMeas probes and every motion is checked against, resting on the
        /// table with the default probe (without one, PtMeas returns the nominal point).
        #[arg(long, conflicts_with = "plan")]
        part: Option<PathBuf>,
        #[arg(long, default_value = "mm")]
        units: Units,
        /// Take the part, its pose and the probe assembly from a plan file instead.
        #[arg(long)]
        plan: Option<PathBuf>,
        /// Clamp the part off its nominal place: moved by DX, DY, DZ (mm) after turning
        /// it RZ degrees about the part frame's z axis (a program must align on it).
        #[arg(long, value_name = "DX,DY,DZ,RZ")]
        place: Option<String>,
    },
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => e.exit(), // --help, --version
        Err(e) => {
            // One line, as for every other user error; `--help` has the rest.
            let text = e.render().to_string();
            let what: Vec<&str> = text
                .lines()
                .take_while(|l| !l.starts_with("Usage:"))
                .map(str::trim)
                .filter(|l| !l.is_empty())
                .collect();
            eprintln!("{} (see hvcmm --help)", what.join(" "));
            return ExitCode::from(2);
        }
    };
    // A closed pipe (`hvcmm import … | head`) ends a command that only prints quietly, as
    // for any Unix tool, instead of a panic in println!. Not for the window, `run` and the
    // server: their sockets and threads report a closed peer as an error.
    #[cfg(unix)]
    if !matches!(
        cli.command,
        None | Some(Command::Run { .. }) | Some(Command::IppServer { .. })
    ) {
        // SAFETY: restoring the default disposition of SIGPIPE on the main thread, before
        // the command starts any thread.
        unsafe {
            libc::signal(libc::SIGPIPE, libc::SIG_DFL);
        }
    }
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// `--frame-stats` or HVCMM_FRAME_STATS (`gpu`: wait for the GPU to time its drawing).
#[cfg(feature = "gui")]
fn frame_stats_env(flag: bool) -> Option<hvcmm::app::window::StatsOptions> {
    let env = std::env::var("HVCMM_FRAME_STATS")
        .ok()
        .filter(|v| !v.is_empty() && v != "0");
    (flag || env.is_some()).then(|| hvcmm::app::window::StatsOptions {
        gpu_sync: env.as_deref() == Some("gpu"),
        orbit_deg: 0.0,
        still_frames: 0,
    })
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        #[cfg(not(feature = "gui"))]
        None => anyhow::bail!(
            "this hvcmm was built without the window (the `gui` feature); see hvcmm --help"
        ),
        #[cfg(feature = "gui")]
        None => hvcmm::app::window::run_window(hvcmm::app::window::WindowOptions {
            open: cli.open.unwrap_or_else(hvcmm::document::sample_part_path),
            exit_after_frames: cli.exit_after_frames,
            size: hvcmm::render::shot::parse_size(&cli.size).map_err(anyhow::Error::msg)?,
            report_ui: cli.report_ui,
            autosave_interval: cli
                .autosave_secs
                .filter(|s| s.is_finite() && *s >= 0.0)
                .map(std::time::Duration::from_secs_f64),
            live: Some(hvcmm::app::live_stylus::LiveOptions {
                device: cli.device,
                lib: cli.lib,
                watch_ctrl_c: true,
                log: true,
                profile: match &cli.profile {
                    Some(p) => Some(hvcmm::device::profile_file::ProfileOverrides::load(p)?),
                    None => None,
                },
            }),
            frame_stats: frame_stats_env(cli.frame_stats),
            results: cli.results,
        }),
        #[cfg(feature = "gui")]
        Some(Command::WindowBench {
            part,
            frames,
            size,
            orbit,
            still,
            gpu_sync,
        }) => hvcmm::app::window::run_window(hvcmm::app::window::WindowOptions {
            open: part,
            exit_after_frames: Some(frames),
            size,
            report_ui: false,
            autosave_interval: None,
            live: Some(hvcmm::app::live_stylus::LiveOptions {
                device: cli.device,
                watch_ctrl_c: true,
                log: false,
                ..Default::default()
            }),
            frame_stats: Some(hvcmm::app::window::StatsOptions {
                gpu_sync,
                orbit_deg: if orbit { 2.0 } else { 0.0 },
                still_frames: still,
            }),
            results: None,
        }),
        Some(Command::Demo) => run_demo(),
        #[cfg(feature = "gui")]
        Some(Command::Render {
            input,
            out,
            view,
            size,
            smooth,
            results,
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
            let r = shot::render_file_with(&input, &out, &opts, results.as_deref())?;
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
        Some(Command::Info {
            part,
            units,
            json,
            faces,
            tolerance,
        }) => {
            let loaded = load_mesh_with(&part, units, tolerance)?;
            if json && faces {
                println!("{}", loaded.info_json_with_faces());
            } else if json {
                println!("{}", loaded.info_json());
            } else {
                print!("{}", loaded.summary(&part));
            }
            Ok(())
        }
        Some(Command::Convert {
            part,
            out,
            units,
            tolerance,
        }) => {
            let loaded = load_mesh_with(&part, units, tolerance)?;
            let bytes = hvcmm::geometry::stl_write::binary_stl(&loaded.mesh);
            hvcmm::project::write_atomic(&out, &bytes)
                .map_err(|e| anyhow::anyhow!("{}: cannot write: {e}", out.display()))?;
            println!(
                "wrote {} ({} triangles)",
                out.display(),
                loaded.mesh.triangles.len()
            );
            Ok(())
        }
        Some(Command::Replay {
            script,
            out,
            profile,
        }) => {
            let report = replay_to_dir_with(&script, &out, load_profile(profile.as_deref())?)?;
            print_report(&report, &out);
            Ok(())
        }
        Some(Command::HapticsFigures { part, profile }) => {
            let profile = load_profile(profile.as_deref())?.unwrap_or_default();
            let block = hvcmm::replay::figures::Block::nist_simple(&part);
            print!("{}", hvcmm::replay::figures::measure(&block, profile)?);
            Ok(())
        }
        Some(Command::Bench {
            part,
            points,
            segments,
            json,
            units,
            repeat,
            load_only,
        }) => hvcmm::bench::cli_bench(
            hvcmm::bench::BenchConfig {
                part,
                points,
                segments,
                units,
                repeat,
                load_only,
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
        Some(Command::Export {
            plan,
            dmis,
            ipp,
            force,
        }) => {
            // One check for both outputs; refused before anything is written.
            let verdict = hvcmm::path::gate::checked_for_output(&plan, force)?;
            if let Some(ipp) = &ipp {
                ipp_io::export_prg(&verdict, ipp)?;
            }
            if let Some(dmis) = &dmis {
                println!("{}", hvcmm::dmis::write_file(&verdict, dmis)?);
            }
            Ok(())
        }
        Some(Command::Check { plan, update }) => {
            if update {
                // The same command the window's Check and a script's Action(CheckPath) run.
                use hvcmm::document::{Command as DocCommand, Document};
                let mut doc = Document::open_plan(&plan)?;
                doc.apply(DocCommand::Path(hvcmm::path::Action::CheckPath))
                    .map_err(|e| anyhow::anyhow!("{}: {e}", plan.display()))?;
                doc.save(&plan)?;
                println!("updated {}", plan.display());
            }
            hvcmm::path::report::check_command(&plan)
        }
        Some(Command::Devices) => hvcmm::live::cli::devices(),
        Some(Command::DeviceCheck {
            device,
            lib,
            seconds,
            profile,
        }) => hvcmm::live::cli::device_check(&device, lib.as_deref(), seconds, profile.as_deref()),
        Some(Command::Import {
            program,
            part,
            units,
            out,
        }) => ipp_io::import(&program, &part, units, &out),
        Some(Command::Run {
            plan,
            ipp,
            force,
            results,
        }) => ipp_io::run(&plan, &ipp, force, results.as_deref()),
        Some(Command::Optimize {
            plan,
            out,
            orient,
            order,
            cone,
        }) => hvcmm::path::optimize::optimize_command(&plan, &out, orient, order, cone),
        Some(Command::IppServer {
            port,
            bind,
            part,
            units,
            plan,
            place,
        }) => {
            let setup = match (&part, &plan) {
                (_, Some(plan)) => ipp_io::ServerSetup::Plan(plan),
                (Some(part), None) => ipp_io::ServerSetup::Part(part, units),
                (None, None) => ipp_io::ServerSetup::Empty,
            };
            let placement = match &place {
                Some(p) => ipp_io::parse_placement(p)?,
                None => hvcmm::math::Isometry::identity(),
            };
            ipp_io::serve(bind, port, setup, placement)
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
    for line in &r.path {
        println!("{line}");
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
