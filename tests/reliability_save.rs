//! No lost work: a child process (this test binary re-executed, see [`save_child`]) saves
//! large plans in a loop with `project::save_plan`; the parent SIGKILLs it after a random
//! delay, many times. After every kill the project file must be the old plan or one of the
//! new ones, complete and loadable — never a mix, a truncation or nothing.
//!
//! Trials: `HVCMM_KILL_TRIALS` (default 30).

mod bin_support;
use bin_support::test_plan;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use hvcmm::machine::HeadAngles;
use hvcmm::math::{Point, Vector};
use hvcmm::plan::Plan;
use hvcmm::project::{load_plan, save_plan};

/// Set in the child's environment: the project file it saves to.
const CHILD_PATH: &str = "HVCMM_SAVE_CHILD_PATH";
/// The generation the child starts at.
const CHILD_FROM: &str = "HVCMM_SAVE_CHILD_FROM";
/// Measuring points per plan (about 0.4 MB of RON).
const POINTS: usize = 1500;

/// Plan number `g`: its name says `g`, and every point is a function of `g`, so a loaded
/// plan can be checked against the one it claims to be.
fn plan(g: u64) -> Plan {
    let mut p = test_plan(&format!("generation {g}"), HeadAngles::default());
    for i in 0..POINTS {
        let x = (g as f64) * 0.001 + i as f64;
        p.add_measuring_point(
            Point::new(x, (x * 0.37).sin() * 50.0, (g % 97) as f64),
            Vector::new((x * 0.1).cos(), (x * 0.1).sin(), 0.5),
        )
        .expect("valid point");
    }
    p
}

fn generation(p: &Plan) -> Option<u64> {
    p.name.strip_prefix("generation ")?.parse().ok()
}

/// The child: when [`CHILD_PATH`] is set, saves generations from [`CHILD_FROM`] on, until
/// killed (a plain `cargo test` run returns at once).
#[test]
fn save_child() {
    let (Ok(path), Ok(from)) = (std::env::var(CHILD_PATH), std::env::var(CHILD_FROM)) else {
        return;
    };
    let path = PathBuf::from(path);
    let from: u64 = from.parse().expect("generation number");
    for g in from.. {
        save_plan(&path, &plan(g)).expect("save");
    }
}

/// Checks the file after a kill; returns its generation.
fn check_file(path: &Path, before: u64) -> u64 {
    let loaded = load_plan(path).unwrap_or_else(|e| panic!("after a kill: {e}"));
    let g = generation(&loaded).expect("a generation name");
    assert!(g >= before, "generation went back from {before} to {g}");
    assert_eq!(loaded.points.len(), POINTS, "generation {g}");
    assert!(
        loaded == plan(g),
        "generation {g} differs from what was saved"
    );
    g
}

struct Lcg(u64);
impl Lcg {
    fn below(&mut self, n: u64) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 33) % n
    }
}

#[test]
fn sigkill_during_saves_never_loses_the_project() {
    let trials: u64 = std::env::var("HVCMM_KILL_TRIALS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(30);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("project.hvcmm.ron");
    save_plan(&path, &plan(0)).unwrap();
    let exe = std::env::current_exe().unwrap();
    let seed = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(1, |d| d.as_nanos() as u64);
    let mut rng = Lcg(seed);
    let mut before = 0u64;
    let (mut unchanged, mut advanced, mut max_gens) = (0, 0, 0);
    let started = Instant::now();
    for _ in 0..trials {
        let mut child = Command::new(&exe)
            .args(["--exact", "save_child", "--test-threads=1", "--quiet"])
            .env(CHILD_PATH, &path)
            .env(CHILD_FROM, (before + 1).to_string())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_micros(rng.below(80_000)));
        child.kill().unwrap(); // SIGKILL
        child.wait().unwrap();
        let g = check_file(&path, before);
        if g == before {
            unchanged += 1;
        } else {
            advanced += 1;
            max_gens = max_gens.max(g - before);
        }
        before = g;
    }
    eprintln!(
        "{trials} SIGKILL trials in {:.1} s (seed {seed}): {unchanged} left the old plan, \
         {advanced} a new one (up to {max_gens} saves per trial); every file complete and loadable",
        started.elapsed().as_secs_f64()
    );
    assert!(
        advanced > 0,
        "the child never completed a save: the test proves nothing"
    );
    // Killed saves leave at most their temporary files behind, never a partial project.
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    for n in &names {
        assert!(
            n == "project.hvcmm.ron" || n.starts_with(".project.hvcmm.ron.tmp-"),
            "unexpected file {n}"
        );
    }
}
