//! Side-by-side timing of lqcontrol against scipy and slycot on the *same* matrices (issue #7).
//!
//! Run by hand, not by CI (CI only compiles it): `benches/compare/run.sh` does the three steps
//!
//! 1. `cargo bench --bench compare -- generate` writes the seeded test systems to
//!    `target/compare/systems.txt` (n = 2, 6, 20, 50, 100, 200, 400 and the 6-state truck seat);
//! 2. `python3 benches/compare/incumbents.py` times scipy and slycot on them and writes
//!    `target/compare/incumbents.txt`;
//! 3. `cargo bench --bench compare -- run` times lqcontrol on the same systems, computes every
//!    solver's relative residual with the same formula, and writes the ratio tables into
//!    `docs/performance.md` between the `compare:begin` and `compare:end` markers.
//!
//! `run.sh` repeats steps 2 and 3 in alternation (`COMPARE_ROUNDS`, default 2), so that a slow
//! period of a shared machine does not fall on one side only: each side keeps its fastest call
//! over its rounds (`target/compare/ours.txt` holds lqcontrol's), and the tables say how many
//! rounds each side had.
//!
//! `cargo bench --bench compare -- accuracy` prints lqcontrol's CARE forward errors against the
//! mpmath solutions of `benches/compare/care_accuracy.py` (the residual formula above has a
//! rounding floor that hides the differences below ~10⁻¹³).
//!
//! Timing rule, identical on both sides: one warm-up call, then calls until 0.5 s have passed and
//! at least 3 calls were made; the fastest call is reported (on a shared VM the minimum is the
//! estimator least disturbed by other load, as Python's `timeit` documentation advises).
use faer::linalg::solvers::Solve;
use faer::Mat;
use lqcontrol::truck_seat::{Actuator, Seat, Weights};
use std::collections::HashMap;
use std::fmt::Write as _;
use std::time::Instant;

#[path = "../../tests/common/mod.rs"]
mod common;

const SIZES: [usize; 7] = [2, 6, 20, 50, 100, 200, 400];
const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/target/compare");
/// The incumbents' fastest calls so far (written by `incumbents.py`) and lqcontrol's (by `run`).
const INCUMBENTS: &str = "incumbents.txt";
const OURS: &str = "ours.txt";

fn main() {
    match std::env::args().nth(1).as_deref() {
        Some("generate") => generate(),
        Some("run") => run(),
        Some("accuracy") => accuracy(),
        _ => eprintln!(
            "compare: nothing to do (use `-- generate`, `-- run` or `-- accuracy`; see \
             benches/compare/run.sh and benches/compare/care_accuracy.py)"
        ),
    }
}

/// lqcontrol's CARE forward error against the mpmath solutions that
/// `benches/compare/care_accuracy.py` wrote (`target/compare/care_exact_<n>.txt`).
fn accuracy() {
    let systems = common::read_blocks(&format!("{DIR}/systems.txt"));
    for n in SIZES {
        let path = format!("{DIR}/care_exact_{n}.txt");
        if !std::path::Path::new(&path).exists() {
            continue;
        }
        let exact = &common::read_blocks(&path)["x"];
        let m = |name: &str| &systems[&format!("{n}/{name}")];
        let x = lqcontrol::care(
            m("a").as_ref(),
            m("b").as_ref(),
            m("q").as_ref(),
            m("r").as_ref(),
        )
        .unwrap()
        .x;
        println!("n = {n}: lqcontrol {:.1e}", fro(&(&x - exact)) / fro(exact));
    }
}

/// The test systems, all from one seeded stream per size (the crate's xoshiro256** generator):
/// `care`/`dare` share a (Gaussian/√n), b (n×m, m = max(1, n/3)), q = ggᵀ + I, r = I;
/// `lyap` uses a shifted to spectral abscissa −0.5 (`as`), `dlyap` a scaled to spectral radius
/// 1/1.1 (`ad`), `expm` a scaled to ‖e‖₁ = 4.
fn generate() {
    let mut out =
        String::from("# lqcontrol comparison systems (benches/compare/main.rs generate)\n");
    for n in SIZES {
        let mut rng = common::Rng::new(7000 + n as u64);
        let m = (n / 3).max(1);
        let sqrt_n = (n as f64).sqrt();
        let a = rng.matrix(n, n);
        let a = Mat::from_fn(n, n, |i, j| a[(i, j)] / sqrt_n);
        let b = rng.matrix(n, m);
        let g = rng.matrix(n, n);
        let q = &g * g.transpose() + Mat::<f64>::identity(n, n);
        let stable = rng.stable_matrix(n, 0.5);
        let radius = eigenvalues(&a).iter().map(|l| l.norm()).fold(0.0, f64::max);
        let ad = Mat::from_fn(n, n, |i, j| a[(i, j)] / (1.1 * radius));
        let e_scale = 4.0 / norm1(&stable);
        let e = Mat::from_fn(n, n, |i, j| stable[(i, j)] * e_scale);
        for (name, mat) in [
            ("a", &a),
            ("b", &b),
            ("q", &q),
            ("r", &Mat::identity(m, m)),
            ("as", &stable),
            ("ad", &ad),
            ("e", &e),
        ] {
            common::write_block(&mut out, &format!("{n}/{name}"), mat);
        }
    }
    let (plant, cost) = truck_seat();
    for (name, mat) in [
        ("a", plant.a()),
        ("b", plant.b()),
        ("q", cost.q()),
        ("r", cost.r()),
    ] {
        common::write_block(&mut out, &format!("truck_seat/{name}"), &mat.to_owned());
    }
    std::fs::create_dir_all(DIR).unwrap();
    // New systems: the measurements of earlier rounds were of other data.
    for earlier in [INCUMBENTS, OURS] {
        let _ = std::fs::remove_file(format!("{DIR}/{earlier}"));
    }
    let path = format!("{DIR}/systems.txt");
    std::fs::write(&path, out).unwrap();
    println!("wrote {path}");
}

/// The paper's 6-state plant with the fitted actuator and the paper's weights (no cross term).
fn truck_seat() -> (lqcontrol::StateSpace, lqcontrol::QuadraticCost) {
    let seat = Seat::table1()
        .with_actuator(Actuator::fitted_to_published_gains())
        .unwrap();
    let plant = seat.augmented_plant().unwrap().select_inputs(&[0]).unwrap();
    let cost = Weights::paper().cost().unwrap();
    assert!(
        cost.n().norm_max() == 0.0,
        "the truck-seat cost has no cross term"
    );
    (plant, cost)
}

fn eigenvalues(a: &Mat<f64>) -> Vec<num_complex::Complex64> {
    lqcontrol::linalg::schur::real_schur(a.as_ref())
        .unwrap()
        .eigenvalues()
}

fn norm1(a: &Mat<f64>) -> f64 {
    (0..a.ncols())
        .map(|j| (0..a.nrows()).map(|i| a[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Fastest wall time in µs (the rule in the module documentation), and the first result.
fn timed<T>(mut f: impl FnMut() -> T) -> (f64, T) {
    let first = f();
    let start = Instant::now();
    let mut samples = Vec::new();
    while samples.len() < 3 || start.elapsed().as_secs_f64() < 0.5 {
        let t = Instant::now();
        std::hint::black_box(f());
        samples.push(t.elapsed().as_secs_f64() * 1e6);
    }
    (samples.into_iter().fold(f64::INFINITY, f64::min), first)
}

/// One measured call: time (µs) and the relative residual of the returned solution.
#[derive(Clone, Copy)]
struct Measured {
    time_us: f64,
    residual: f64,
}

fn run() {
    let systems = common::read_blocks(&format!("{DIR}/systems.txt"));
    let incumbents_path = format!("{DIR}/{INCUMBENTS}");
    let incumbents_text = std::fs::read_to_string(&incumbents_path)
        .unwrap_or_else(|e| panic!("{incumbents_path}: {e} (run incumbents.py first)"));
    // (routine, size, solver) → measurement; '#' lines describe the incumbents' versions and
    // count their rounds.
    let mut theirs: HashMap<(String, String, String), Measured> = HashMap::new();
    let mut provenance = Vec::new();
    let mut rounds = Rounds::default();
    for line in incumbents_text.lines() {
        if let Some(comment) = line.strip_prefix('#') {
            match rounds_line(comment) {
                Some(k) => rounds.incumbents = k,
                None => provenance.push(comment.trim().to_string()),
            }
            continue;
        }
        let f: Vec<&str> = line.split_whitespace().collect();
        if f.len() == 5 {
            theirs.insert(
                (f[0].into(), f[1].into(), f[2].into()),
                Measured {
                    time_us: f[3].parse().unwrap(),
                    residual: f[4].parse().unwrap(),
                },
            );
        }
    }
    let mut ours: Vec<(&str, String, Measured)> = Vec::new();
    let mut sizes: Vec<String> = vec!["truck_seat".into()];
    sizes.extend(SIZES.iter().map(|n| n.to_string()));
    for size in &sizes {
        let m = |name: &str| &systems[&format!("{size}/{name}")];
        let (a, b, q, r) = (m("a"), m("b"), m("q"), m("r"));
        let mut record = |routine: &'static str, (time_us, residual): (f64, f64)| {
            eprintln!("{routine:>6} {size:>10}: {time_us:12.1} µs, residual {residual:.1e}");
            ours.push((routine, size.clone(), Measured { time_us, residual }));
        };
        let (t, x) = timed(|| lqcontrol::care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()));
        record("care", (t, care_residual(a, b, q, r, &x.unwrap().x)));
        if size == "truck_seat" {
            let (plant, cost) = truck_seat();
            let (t, x) = timed(|| lqcontrol::lqr(&plant, &cost));
            record("lqr", (t, care_residual(a, b, q, r, &x.unwrap().x)));
            continue;
        }
        let (a_s, a_d, e) = (m("as"), m("ad"), m("e"));
        let (t, x) = timed(|| lqcontrol::dare(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()));
        record("dare", (t, dare_residual(a, b, q, r, &x.unwrap().x)));
        let (t, x) = timed(|| lqcontrol::lyap(a_s.as_ref(), q.as_ref()));
        record("lyap", (t, lyap_residual(a_s, q, &x.unwrap())));
        let (t, x) = timed(|| lqcontrol::dlyap(a_d.as_ref(), q.as_ref()));
        record("dlyap", (t, dlyap_residual(a_d, q, &x.unwrap())));
        let (t, x) = timed(|| lqcontrol::expm(e.as_ref()));
        x.unwrap();
        record("expm", (t, f64::NAN));
    }
    rounds.ours = keep_fastest_of_earlier_rounds(&mut ours);
    let table = ratio_tables(&ours, &theirs, &provenance, rounds);
    println!("{table}");
    splice_into_performance_md(&table);
}

/// How many alternating rounds each side's fastest calls were taken over.
#[derive(Clone, Copy, Default)]
struct Rounds {
    incumbents: usize,
    ours: usize,
}

/// k of a "rounds k" comment line.
fn rounds_line(comment: &str) -> Option<usize> {
    comment.trim().strip_prefix("rounds ")?.parse().ok()
}

/// Replaces each of this round's times in `ours` by the fastest of it and the earlier rounds'
/// (from `ours.txt`, then rewritten) and returns the number of rounds, this one included.
/// The residuals are the same computation in every round.
fn keep_fastest_of_earlier_rounds(ours: &mut [(&str, String, Measured)]) -> usize {
    let path = format!("{DIR}/{OURS}");
    let mut earlier: HashMap<(String, String), f64> = HashMap::new();
    let mut rounds = 0;
    for line in std::fs::read_to_string(&path).unwrap_or_default().lines() {
        if let Some(comment) = line.strip_prefix('#') {
            rounds = rounds_line(comment).unwrap_or(rounds);
            continue;
        }
        if let [routine, size, time_us, _] = line.split_whitespace().collect::<Vec<_>>()[..] {
            earlier.insert((routine.into(), size.into()), time_us.parse().unwrap());
        }
    }
    let mut out = format!("# rounds {}\n", rounds + 1);
    for (routine, size, m) in ours.iter_mut() {
        if let Some(&t) = earlier.get(&(routine.to_string(), size.clone())) {
            m.time_us = m.time_us.min(t);
        }
        writeln!(out, "{routine} {size} {:.3} {:.3e}", m.time_us, m.residual).unwrap();
    }
    std::fs::write(&path, out).unwrap();
    rounds + 1
}

/// The tables: one per routine, one row per size, with each solver's time and residual.
fn ratio_tables(
    ours: &[(&str, String, Measured)],
    theirs: &HashMap<(String, String, String), Measured>,
    provenance: &[String],
    rounds: Rounds,
) -> String {
    let mut s = String::new();
    writeln!(
        s,
        "Generated by `benches/compare/run.sh` on {} on {}. lqcontrol {} ({}, faer {}, one \
         thread). Incumbents: {}. Times: each side's fastest call over its rounds, the sides \
         alternating (incumbents {}, lqcontrol {} rounds).\n",
        command_output("date", &["+%Y-%m-%d"]),
        machine(),
        env!("CARGO_PKG_VERSION"),
        command_output("rustc", &["--version"]),
        locked_version("faer"),
        provenance.join("; "),
        rounds.incumbents,
        rounds.ours,
    )
    .unwrap();
    let routines = ["lqr", "care", "dare", "lyap", "dlyap", "expm"];
    for routine in routines {
        let rows: Vec<_> = ours.iter().filter(|(r, _, _)| *r == routine).collect();
        if rows.is_empty() {
            continue;
        }
        let solvers = incumbent_solvers(routine);
        writeln!(s, "### `{routine}`\n").unwrap();
        let mut header = String::from("| n | lqcontrol |");
        let mut rule = String::from("| --- | --- |");
        for solver in solvers {
            write!(header, " {solver} | ratio |").unwrap();
            rule.push_str(" --- | --- |");
        }
        if routine != "expm" {
            header.push_str(" residual: lqcontrol |");
            rule.push_str(" --- |");
            for solver in solvers {
                write!(header, " {solver} |").unwrap();
                rule.push_str(" --- |");
            }
        }
        writeln!(s, "{header}\n{rule}").unwrap();
        for (_, size, mine) in rows {
            let mut line = format!("| {size} | {} |", fmt_time(mine.time_us));
            let found: Vec<_> = solvers
                .iter()
                .map(|solver| {
                    let key = (routine.to_string(), size.clone(), solver.to_string());
                    theirs.get(&key).copied()
                })
                .collect();
            for theirs in &found {
                match theirs {
                    Some(t) if t.time_us.is_nan() => line.push_str(" failed | — |"),
                    Some(t) => write!(
                        line,
                        " {} | {:.2} |",
                        fmt_time(t.time_us),
                        mine.time_us / t.time_us
                    )
                    .unwrap(),
                    None => line.push_str(" — | — |"),
                }
            }
            if routine != "expm" {
                write!(line, " {:.1e} |", mine.residual).unwrap();
                for theirs in &found {
                    match theirs {
                        Some(t) if t.residual.is_nan() => line.push_str(" — |"),
                        Some(t) => write!(line, " {:.1e} |", t.residual).unwrap(),
                        None => line.push_str(" — |"),
                    }
                }
            }
            writeln!(s, "{line}").unwrap();
        }
        if let Some(growth) = growth_exponents(routine, ours, theirs, solvers) {
            writeln!(s, "\n{growth}").unwrap();
        }
        s.push('\n');
    }
    s
}

/// "Cost grows as n^p from n = 50 to 400" for each solver: p = log(t₄₀₀/t₅₀)/log 8.
fn growth_exponents(
    routine: &str,
    ours: &[(&str, String, Measured)],
    theirs: &HashMap<(String, String, String), Measured>,
    solvers: &[&str],
) -> Option<String> {
    let (lo, hi) = ("50", "400");
    let exponent = |t_lo: f64, t_hi: f64| (t_hi / t_lo).ln() / (400.0f64 / 50.0).ln();
    let mine = |size: &str| {
        ours.iter()
            .find(|(r, s, _)| *r == routine && s == size)
            .map(|(_, _, m)| m.time_us)
    };
    let mut parts = vec![format!("lqcontrol {:.2}", exponent(mine(lo)?, mine(hi)?))];
    for solver in solvers {
        let t = |size: &str| {
            theirs
                .get(&(routine.to_string(), size.to_string(), solver.to_string()))
                .map(|m| m.time_us)
                .filter(|t| t.is_finite())
        };
        if let (Some(t_lo), Some(t_hi)) = (t(lo), t(hi)) {
            parts.push(format!("{solver} {:.2}", exponent(t_lo, t_hi)));
        }
    }
    Some(format!(
        "Cost grows as n^p from n = 50 to 400 (time ratio, log base 8): {}.",
        parts.join(", ")
    ))
}

/// Which incumbent solvers `incumbents.py` times for a routine (its names).
fn incumbent_solvers(routine: &str) -> &'static [&'static str] {
    match routine {
        "lqr" => &["scipy", "slycot", "python-control"],
        "care" | "dare" | "lyap" | "dlyap" => &["scipy", "slycot"],
        _ => &["scipy"],
    }
}

fn fmt_time(us: f64) -> String {
    if us < 1e3 {
        format!("{us:.1} µs")
    } else if us < 1e6 {
        format!("{:.2} ms", us / 1e3)
    } else {
        format!("{:.2} s", us / 1e6)
    }
}

/// The first line a command prints, or "(unknown)".
fn command_output(program: &str, args: &[&str]) -> String {
    std::process::Command::new(program)
        .args(args)
        .output()
        .ok()
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .and_then(|s| s.lines().next().map(str::trim).map(String::from))
        .unwrap_or_else(|| "(unknown)".into())
}

/// CPU model and core count (Linux's /proc/cpuinfo; "(machine unknown)" elsewhere).
fn machine() -> String {
    let info = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let model = info
        .lines()
        .find_map(|l| {
            l.strip_prefix("model name")
                .map(|m| m.trim_start_matches([' ', '\t', ':']))
        })
        .unwrap_or("(machine unknown)");
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    format!("\"{model}\", {cores} cores")
}

/// The version Cargo.lock pins for a package.
fn locked_version(package: &str) -> String {
    let lock = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/Cargo.lock"))
        .unwrap_or_default();
    let header = format!("name = \"{package}\"");
    let mut lines = lock.lines();
    while let Some(line) = lines.next() {
        if line == header {
            if let Some(v) = lines.next().and_then(|l| l.strip_prefix("version = ")) {
                return v.trim_matches('"').to_string();
            }
        }
    }
    "(unknown)".into()
}

/// Replaces the text between the markers in docs/performance.md (appends them if absent).
fn splice_into_performance_md(table: &str) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/performance.md");
    let doc = std::fs::read_to_string(path).unwrap();
    let (begin, end) = ("<!-- compare:begin -->", "<!-- compare:end -->");
    let block = format!("{begin}\n{table}{end}");
    let doc = match (doc.find(begin), doc.find(end)) {
        (Some(b), Some(e)) if b < e => format!("{}{}{}", &doc[..b], block, &doc[e + end.len()..]),
        _ => format!("{doc}\n{block}\n"),
    };
    std::fs::write(path, doc).unwrap();
    println!("updated {path}");
}

// Relative residuals, the same formulas as incumbents.py: ‖Res‖_F over the sum of the Frobenius
// norms of the equation's terms.

fn fro(m: &Mat<f64>) -> f64 {
    m.norm_l2()
}

fn care_residual(a: &Mat<f64>, b: &Mat<f64>, q: &Mat<f64>, r: &Mat<f64>, x: &Mat<f64>) -> f64 {
    let g = b * r.partial_piv_lu().solve(b.transpose());
    let atx = a.transpose() * x;
    let xgx = x * &g * x;
    let res = &atx + atx.transpose() - &xgx + q;
    fro(&res) / (2.0 * fro(&atx) + fro(&xgx) + fro(q))
}

fn dare_residual(a: &Mat<f64>, b: &Mat<f64>, q: &Mat<f64>, r: &Mat<f64>, x: &Mat<f64>) -> f64 {
    let atxa = a.transpose() * x * a;
    let atxb = a.transpose() * x * b;
    let gain = r + b.transpose() * x * b;
    let quad = &atxb * gain.partial_piv_lu().solve(atxb.transpose());
    let res = &atxa - x - &quad + q;
    fro(&res) / (fro(&atxa) + fro(x) + fro(&quad) + fro(q))
}

fn lyap_residual(a: &Mat<f64>, q: &Mat<f64>, x: &Mat<f64>) -> f64 {
    let ax = a * x;
    let res = &ax + ax.transpose() + q;
    fro(&res) / (2.0 * fro(&ax) + fro(q))
}

fn dlyap_residual(a: &Mat<f64>, q: &Mat<f64>, x: &Mat<f64>) -> f64 {
    let axa = a * x * a.transpose();
    let res = &axa - x + q;
    fro(&res) / (fro(&axa) + fro(x) + fro(q))
}
