//! Speed benchmark of the coupled solver (issue 3): the 10-coach LHB train at 44 m/s over the
//! 25.28 m span of the seed inventory on track R2, dt = 1 ms, for element lengths 1, 0.5 and
//! 0.25 m. Prints wall time, steps, µs per step, steps per second, the DOF counts and
//! the kilobytes of coefficients the fused M/C product reads a step.
//!
//! Run: `cargo bench --bench coupled_step` (release profile; single thread). Results are
//! recorded in docs/performance.md. A speed target belongs here, never in a timed test.
//!
//! Besides wall time the benchmark reports the CPU time the thread was actually scheduled
//! (`/proc/thread-self/schedstat`, Linux), which is what to compare on a shared machine: wall
//! time there includes the time the thread waited for a core.
//!
//! Arguments (after `--`): element lengths to run instead of all three, and `--reps N` for the
//! number of timed runs per row (default 3, best kept). For an instruction count, which the
//! other engineers' builds on this shared machine do not disturb, run one row once under
//! callgrind: `valgrind --tool=callgrind target/release/deps/coupled_step-* 0.5 --reps 1`.

use std::path::Path;
use std::time::Instant;

use spancheck::fe::band::FusedPair;
use spancheck::fe::Structure;
use spancheck::model::inventory;
use spancheck::solver::coupled::CoupledSystem;
use spancheck::solver::profile::Smooth;
use spancheck::solver::vehicle::Consist;
use spancheck::solver::Newmark;

/// Nanoseconds this thread has run on a CPU, if the kernel tells (Linux schedstat).
fn thread_cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

fn main() {
    let mut lengths = Vec::new();
    let mut reps = 3;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        if a == "--reps" {
            reps = args
                .next()
                .and_then(|n| n.parse().ok())
                .expect("--reps takes a count");
        } else if let Ok(h) = a.parse::<f64>() {
            lengths.push(h);
        }
        // Anything else (cargo passes `--bench`) is ignored.
    }
    if lengths.is_empty() {
        lengths = vec![1.0, 0.5, 0.25];
    }
    let inv = inventory::load(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/bridges/indian-railways.toml"
    )))
    .expect("seed inventory loads");
    let bridge = inv.bridge("IR-25.28").expect("25.28 m span");
    let track = inv.track("R2").expect("track R2");
    let consist = Consist::coaches(&inv.trains[0], &inv.vehicles);
    let newmark = Newmark {
        dt_s: 1e-3,
        beta: 0.25,
        gamma: 0.5,
    };
    println!(
        "{:>9} {:>6} {:>6} {:>9} {:>8} {:>10} {:>10} {:>12} {:>12} {:>20} {:>9}",
        "elem [m]",
        "n_s",
        "n_v",
        "setup ms",
        "steps",
        "run [s]",
        "µs/step",
        "steps/s",
        "cpu µs/step",
        "peak w [m]",
        "M/C KB"
    );
    for h in lengths {
        let mut b = bridge.clone();
        b.element_length_m = h;
        let s =
            Structure::with_track(&b, track, inv.analysis.approach_length_m).expect("structure");
        let t0 = Instant::now();
        let sys = CoupledSystem::new(&s, &consist, newmark).expect("system");
        let setup = t0.elapsed();
        // Best of several runs, to damp noise from the other core.
        let mut best = f64::INFINITY;
        let mut best_cpu = f64::INFINITY;
        let mut steps = 0;
        let mut peak = 0.0;
        for _ in 0..reps {
            let (t, cpu) = (Instant::now(), thread_cpu_ns());
            let r = sys.run(44.0, &Smooth).expect("run");
            best = best.min(t.elapsed().as_secs_f64());
            if let (Some(a), Some(b)) = (cpu, thread_cpu_ns()) {
                best_cpu = best_cpu.min((b - a) as f64 * 1e-9);
            }
            steps = r.stats.steps;
            peak = r.max_midspan_displacement_m();
        }
        let (ns, nv) = sys.dofs();
        // Coefficients the fused M/C product reads (see `FusedPair`), KB.
        let mc_kb = FusedPair::new(&s.mass, &s.damping).coefficient_bytes() as f64 / 1024.0;
        println!(
            "{:>9.2} {:>6} {:>6} {:>9.2} {:>8} {:>10.3} {:>10.2} {:>12.0} {:>12.2} {:>20.13e} {:>9.1}",
            h,
            ns,
            nv,
            setup.as_secs_f64() * 1e3,
            steps,
            best,
            best / steps as f64 * 1e6,
            steps as f64 / best,
            best_cpu / steps as f64 * 1e6,
            peak,
            mc_kb
        );
    }
}
