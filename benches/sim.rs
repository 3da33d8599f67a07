//! Benchmark table: the paper preset (60 s at dt = 1 ms) and follower-steps per second on
//! sparse random connected networks of 10 … 100,000 followers, on one thread and on all. Run with
//! `cargo bench --no-default-features --features parallel --bench sim` (release build). Prints a Markdown table;
//! timings vary with machine load, so compare rows of one run, not numbers across runs.

use containment::sim::presets::{self, SwarmModel};
use containment::sim::{Run, Simulation};
use std::time::Instant;

fn time<F: FnMut()>(mut f: F) -> f64 {
    let t = Instant::now();
    f();
    t.elapsed().as_secs_f64()
}

fn best_of<F: FnMut() -> f64>(n: usize, mut f: F) -> f64 {
    (0..n).map(|_| f()).fold(f64::INFINITY, f64::min)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let quick = args.iter().any(|a| a == "--quick");
    let max_n: usize = args
        .iter()
        .position(|a| a == "--max-n")
        .and_then(|i| args.get(i + 1))
        .and_then(|s| s.parse().ok())
        .unwrap_or(10_000);
    let arg = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
    };
    // `--min-n N` and `--model auv|point` narrow the scaling table (for profiling one row).
    let min_n: usize = arg("--min-n").and_then(|s| s.parse().ok()).unwrap_or(0);
    let only_model = arg("--model").map(String::as_str);
    // `--repeat K`: each scaling row is the best of K fresh runs (this VM's timings wander).
    let repeat: usize = arg("--repeat")
        .and_then(|s| s.parse().ok())
        .unwrap_or(1)
        .max(1);

    // `--no-paper` skips the paper rows (for profiling the scaling rows alone).
    if !args.iter().any(|a| a == "--no-paper") {
        paper_rows(quick);
    }
    let threads = rayon::current_num_threads();
    println!(
        "\n## Scaling: sparse random connected graphs (ring lattice ±2 + n/10 chords), dt = 1 ms, 1 thread vs {threads}, best of {repeat}\n"
    );
    println!(
        "| model | followers | edges | steps | threads | wall [s] | ns per follower-step | follower-steps/s | real-time factor | speed-up vs 1 thread |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let mut sizes = vec![10usize, 100, 1_000, 5_000, 10_000, 100_000];
    sizes.retain(|&n| n <= max_n && n >= min_n);
    for model in [SwarmModel::DoubleIntegrator, SwarmModel::Auv] {
        let name = match model {
            SwarmModel::DoubleIntegrator => "point",
            SwarmModel::TwoLinkArm => "arm",
            SwarmModel::Auv => "auv",
        };
        if only_model.is_some_and(|m| m != name) {
            continue;
        }
        for &n in &sizes {
            let s = presets::swarm(n, model, 7);
            let budget = if quick { 2e5 } else { 2e6 };
            let steps = ((budget / n as f64) as u64).clamp(20, 20_000);
            let mut one_thread = None;
            for pool_threads in [1, threads] {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(pool_threads)
                    .build()
                    .expect("thread pool");
                let mut sim = Simulation::new(&s).expect("swarm preset is valid");
                let mut wall = f64::INFINITY;
                for _ in 0..repeat {
                    sim = Simulation::new(&s).expect("swarm preset is valid");
                    wall = wall.min(pool.install(|| {
                        time(|| {
                            for _ in 0..steps {
                                sim.step().expect("swarm does not diverge");
                            }
                        })
                    }));
                }
                let per = wall * 1e9 / (steps as f64 * n as f64);
                let rtf = steps as f64 * s.integration.dt_secs / wall;
                let base = *one_thread.get_or_insert(wall);
                println!(
                    "| {model:?} | {n} | {} | {steps} | {pool_threads} | {wall:.3} | {per:.0} | {:.2e} | {rtf:.2}× | {:.2}× |",
                    sim.topology().num_edges(),
                    1e9 / per,
                    base / wall
                );
                if threads == 1 {
                    break;
                }
            }
        }
    }
}

/// The paper preset: stepping alone, through delayed and lossy channels, as a `Run`, and the CLI
/// as a whole process.
fn paper_rows(quick: bool) {
    println!("## Paper preset, t_end = 60 s, dt = 1 ms (60,000 RK4 steps, 5 AUVs)\n");
    println!("| what | wall [s] (best of 3) | real-time factor | vs 0.15 s target |");
    println!("|---|---|---|---|");
    let paper = presets::paper();
    let steps = (paper.integration.t_end_secs / paper.integration.dt_secs).round() as u64;
    let reps = if quick { 1 } else { 3 };
    let bare = best_of(reps, || {
        let mut sim = Simulation::new(&paper).expect("paper preset is valid");
        time(|| {
            for _ in 0..steps {
                sim.step().expect("paper run does not diverge");
            }
        })
    });
    println!(
        "| Simulation::step only | {bare:.3} | {:.0}× | {:.2}× |",
        60.0 / bare,
        bare / 0.15
    );
    // The same run through delayed channels (50 ms on the ring: history, interpolation) and
    // through lossy ones (10 % on every link: held messages), to price the channel path.
    for (what, scenario) in [
        (
            "paper-delay (50 ms ring), step only",
            presets::paper_delay(),
        ),
        ("paper, 10 % loss on every link, step only", {
            let mut s = presets::paper();
            s.network.loss_probability = 0.1;
            s
        }),
    ] {
        let wall = best_of(reps, || {
            let mut sim = Simulation::new(&scenario).expect("valid");
            time(|| {
                for _ in 0..steps {
                    sim.step().expect("does not diverge");
                }
            })
        });
        println!(
            "| {what} | {wall:.3} | {:.0}× | {:.2}× |",
            60.0 / wall,
            wall / 0.15
        );
    }
    let full = best_of(reps, || {
        let mut run = Run::new(&paper, 256 << 20).expect("paper preset is valid");
        time(|| {
            run.run_to(60.0, |_| {})
                .expect("paper run does not diverge")
        })
    });
    println!(
        "| Run (metrics + hull QPs + recording every 10 ms) | {full:.3} | {:.0}× | {:.2}× |",
        60.0 / full,
        full / 0.15
    );
    let pipelined = best_of(reps, || {
        let mut run = Run::new(&paper, 256 << 20).expect("paper preset is valid");
        time(|| {
            run.run_to_pipelined(60.0, |_| {}, |_| {})
                .expect("paper run does not diverge")
        })
    });
    println!(
        "| the same, samples finished on a second thread (`Run::run_to_pipelined`, as the CLI) | {pipelined:.3} | {:.0}× | {:.2}× |",
        60.0 / pipelined,
        pipelined / 0.15
    );

    // The whole process, as a user runs it: 60 s simulated, trajectory.csv, summary.json and the
    // four SVG figures written (this build's `containment` binary).
    let dir = std::env::temp_dir().join(format!("containment-bench-{}", std::process::id()));
    let process = best_of(if quick { 1 } else { 5 }, || {
        time(|| {
            let status = std::process::Command::new(env!("CARGO_BIN_EXE_containment"))
                .args(["run", "paper", "--out"])
                .arg(&dir)
                .stderr(std::process::Stdio::null())
                .status()
                .expect("the containment binary runs");
            assert!(status.success(), "containment run paper failed");
        })
    });
    let _ = std::fs::remove_dir_all(&dir);
    println!(
        "| `containment run paper --out DIR` (whole process, files written) | {process:.3} | {:.0}× | {:.2}× of the 0.12 s end-to-end target |",
        60.0 / process,
        process / 0.12
    );
}
