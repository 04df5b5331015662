//! Recovers the actuator constants (a, b) — and the sample time Ts, and the weight r — from the six
//! gains printed in Section 6 of the paper, by nonlinear least squares with this crate's own
//! `lqrd`: the evidence behind `Actuator::fitted_to_published_gains()`.
//!
//! Residuals: the relative errors (fᵢ(θ) − pᵢ)/pᵢ of the six gains, pᵢ = printed value/1000 V/m
//! (the printed "×10³" read as mV/m). Parameters in logarithms: θ = (ln(−a), ln b, ln Ts[, ln r]).
//! Method: a coarse grid over (b, Ts) from Table 1's a, then Levenberg–Marquardt with central
//! difference Jacobians.
//!
//! Run: `cargo run --release --example fit_actuator`

use lqcontrol::truck_seat::{Actuator, Sampling, Seat, Weights, PUBLISHED_GAINS};

/// θ = (ln(−a), ln b, ln Ts, ln r): the six relative gain errors, or None if no design exists.
fn residuals(theta: &[f64]) -> Option<[f64; 6]> {
    let actuator = Actuator {
        a: -theta[0].exp(),
        b: theta[1].exp(),
    };
    let ts = theta[2].exp();
    let r = theta.get(3).map_or(Weights::paper().r, |v| v.exp());
    let seat = Seat::table1().with_actuator(actuator).ok()?;
    let design = seat
        .design(&Weights::paper().with_r(r), Sampling::Zoh { ts })
        .ok()?;
    let g = design.gains();
    Some(std::array::from_fn(|i| {
        (g[i] - PUBLISHED_GAINS[i] / 1000.0) / (PUBLISHED_GAINS[i] / 1000.0)
    }))
}

fn cost(theta: &[f64]) -> f64 {
    residuals(theta).map_or(f64::INFINITY, |r| r.iter().map(|v| v * v).sum())
}

/// Levenberg–Marquardt on `theta`; returns the final parameters and cost.
fn levenberg_marquardt(mut theta: Vec<f64>) -> (Vec<f64>, f64) {
    let p = theta.len();
    let mut lambda = 1e-3;
    let mut current = cost(&theta);
    for _ in 0..200 {
        let Some(r0) = residuals(&theta) else { break };
        // Central-difference Jacobian J (6 × p).
        let mut jac = vec![[0.0f64; 6]; p];
        for k in 0..p {
            let h = 1e-6;
            let mut up = theta.clone();
            let mut dn = theta.clone();
            up[k] += h;
            dn[k] -= h;
            let (Some(ru), Some(rd)) = (residuals(&up), residuals(&dn)) else {
                return (theta, current);
            };
            for i in 0..6 {
                jac[k][i] = (ru[i] - rd[i]) / (2.0 * h);
            }
        }
        // (JᵀJ + λ diag(JᵀJ)) δ = −Jᵀr, solved as a small dense system.
        let mut m = faer::Mat::<f64>::zeros(p, p);
        let mut g = faer::Mat::<f64>::zeros(p, 1);
        for a in 0..p {
            for b in 0..p {
                m[(a, b)] = (0..6).map(|i| jac[a][i] * jac[b][i]).sum();
            }
            g[(a, 0)] = -(0..6).map(|i| jac[a][i] * r0[i]).sum::<f64>();
        }
        let mut improved = false;
        for _ in 0..20 {
            let damped = faer::Mat::from_fn(p, p, |a, b| {
                m[(a, b)] * if a == b { 1.0 + lambda } else { 1.0 }
            });
            let delta = faer::linalg::solvers::Solve::solve(&damped.partial_piv_lu(), g.as_ref());
            let trial: Vec<f64> = (0..p).map(|k| theta[k] + delta[(k, 0)]).collect();
            let c = cost(&trial);
            if c < current {
                let step: f64 = (0..p).map(|k| delta[(k, 0)].abs()).fold(0.0, f64::max);
                theta = trial;
                current = c;
                lambda = (lambda / 3.0).max(1e-12);
                improved = step > 1e-12;
                break;
            }
            lambda *= 4.0;
        }
        if !improved {
            break;
        }
    }
    (theta, current)
}

fn report(label: &str, theta: &[f64], c: f64) {
    println!(
        "{label}: a = {:.6} (m/s)/V, b = {:.5e} (m/s)/N, Ts = {:.6} ms{}; rms relative gain error {:.2e}",
        -theta[0].exp(),
        theta[1].exp(),
        1e3 * theta[2].exp(),
        theta.get(3).map_or(String::new(), |v| format!(", r = 10^{:.4}", v.exp().log10())),
        (c / 6.0).sqrt()
    );
    if let Some(r) = residuals(theta) {
        println!(
            "    relative errors per gain: {}",
            r.iter()
                .map(|v| format!("{v:+.1e}"))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
}

fn main() {
    let table1 = Actuator::table1();
    println!("Fitting (a, b, Ts) to the six published gains (printed ×10³ read as mV/m).");
    println!("Start: a from Table 1 ({}), a grid over b ∈ [1e-6, 1e-4] (m/s)/N and Ts ∈ {{0.5, 1, 2, 5}} ms.", table1.a);
    let mut best = (vec![0.0; 3], f64::INFINITY);
    for bi in 0..=16 {
        let b = 1e-6 * 10f64.powf(bi as f64 / 8.0);
        for ts in [0.5e-3, 1e-3, 2e-3, 5e-3] {
            let theta = vec![(-table1.a).ln(), b.ln(), f64::ln(ts)];
            let c = cost(&theta);
            if c < best.1 {
                best = (theta, c);
            }
        }
    }
    report("grid best", &best.0, best.1);
    let (theta, c) = levenberg_marquardt(best.0);
    report("fit (a, b, Ts)", &theta, c);
    let mut with_r = theta.clone();
    with_r.push(Weights::paper().r.ln());
    let (theta_r, c_r) = levenberg_marquardt(with_r);
    report("fit (a, b, Ts, r)", &theta_r, c_r);
    let fitted = Actuator::fitted_to_published_gains();
    let shipped = [(-fitted.a).ln(), fitted.b.ln(), f64::ln(1e-3)];
    report("shipped constants (Ts = 1 ms)", &shipped, cost(&shipped));
    println!(
        "Table 1 prints a = {:.4e}, b = {:.4e}; the fitted b is {:.1}× |b| with the opposite sign.",
        table1.a,
        table1.b,
        theta[1].exp() / table1.b.abs()
    );
}
