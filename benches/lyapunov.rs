//! lyap, dlyap and covar at n = 6, 50, 200, lyap_descriptor and dlyap_descriptor (E = G + 3I)
//! at the same sizes, covar of the 6-state truck-seat closed loop, and dlyap at n = 20 with
//! its input built after heap churn (the padding-rows effect of `docs/performance.md`).
use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use faer::Mat;
use lqcontrol::truck_seat::{Actuator, Sampling, Seat, Weights};

#[path = "../tests/common/mod.rs"]
mod common;

/// A stable random matrix (spectral abscissa −0.5) and a random Q = GGᵀ.
fn problem(n: usize) -> (Mat<f64>, Mat<f64>) {
    let mut rng = common::Rng::new(n as u64 + 17);
    let a = rng.stable_matrix(n, 0.5);
    let g = rng.matrix(n, n);
    (a, &g * g.transpose())
}

fn spectral_radius(a: &Mat<f64>) -> f64 {
    lqcontrol::linalg::schur::real_schur(a.as_ref())
        .unwrap()
        .eigenvalues()
        .iter()
        .map(|l| l.norm())
        .fold(0.0, f64::max)
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("lyapunov");
    for n in [6usize, 50, 200] {
        let (a, q) = problem(n);
        let rho = spectral_radius(&a);
        let ad = Mat::from_fn(n, n, |i, j| a[(i, j)] / (1.1 * rho));
        g.bench_with_input(BenchmarkId::new("lyap", n), &(&a, &q), |b, (a, q)| {
            b.iter(|| lqcontrol::lyap(black_box(a.as_ref()), q.as_ref()).unwrap())
        });
        g.bench_with_input(BenchmarkId::new("dlyap", n), &(&ad, &q), |b, (a, q)| {
            b.iter(|| lqcontrol::dlyap(black_box(a.as_ref()), q.as_ref()).unwrap())
        });
        // The same pencils' eigenvalues with a descriptor: A·E and (A/1.1ρ)·E against E.
        let e = &common::Rng::new(n as u64 + 99).matrix(n, n) + Mat::<f64>::identity(n, n) * 3.0;
        let (ae, ade) = (&a * &e, &ad * &e);
        g.bench_with_input(
            BenchmarkId::new("lyap_descriptor", n),
            &(&ae, &e, &q),
            |b, (a, e, q)| {
                b.iter(|| {
                    lqcontrol::lyap_descriptor(black_box(a.as_ref()), e.as_ref(), q.as_ref())
                        .unwrap()
                })
            },
        );
        g.bench_with_input(
            BenchmarkId::new("dlyap_descriptor", n),
            &(&ade, &e, &q),
            |b, (a, e, q)| {
                b.iter(|| {
                    lqcontrol::dlyap_descriptor(black_box(a.as_ref()), e.as_ref(), q.as_ref())
                        .unwrap()
                })
            },
        );
        let sys = lqcontrol::StateSpace::continuous(
            a.as_ref(),
            Mat::<f64>::identity(n, n).as_ref(),
            Mat::<f64>::identity(n, n).as_ref(),
            Mat::<f64>::zeros(n, n).as_ref(),
        )
        .unwrap();
        g.bench_with_input(BenchmarkId::new("covar", n), &(&sys, &q), |b, (s, q)| {
            b.iter(|| lqcontrol::covar(black_box(s), q.as_ref()).unwrap())
        });
    }
    let seat = Seat::table1()
        .with_actuator(Actuator::fitted_to_published_gains())
        .unwrap();
    let design = seat
        .design(&Weights::paper(), Sampling::Continuous)
        .unwrap();
    let closed = seat
        .augmented_plant()
        .unwrap()
        .with_state_feedback(design.k.as_ref(), 0..1)
        .unwrap();
    let w = faer::mat![[seat.floor.intensity]];
    g.bench_function("covar/truck_seat_6", |b| {
        b.iter(|| lqcontrol::covar(black_box(&closed), w.as_ref()).unwrap())
    });
    // After heap churn: freed chunks hold pointers, which read as subnormal doubles in the
    // uninitialised padding rows of a matrix the caller builds with faer (20 rows: stride 24).
    // Before the crate copied its inputs to zero-padded storage (`linalg::padded`) this call
    // took ~10 × its fresh-heap time (200 against 19 µs by hand).
    let a2 = faer::mat![[-1.0, 0.5], [0.2, -2.0]];
    let (b2, q2, r2) = (
        faer::mat![[1.0], [0.5]],
        Mat::<f64>::identity(2, 2),
        faer::mat![[1.0]],
    );
    for _ in 0..1000 {
        black_box(lqcontrol::care(a2.as_ref(), b2.as_ref(), q2.as_ref(), r2.as_ref()).unwrap());
    }
    let (a20, q20) = problem(20);
    let rho = spectral_radius(&a20);
    let a20 = Mat::from_fn(20, 20, |i, j| a20[(i, j)] / (1.1 * rho));
    g.bench_function("dlyap/20_after_heap_churn", |b| {
        b.iter(|| lqcontrol::dlyap(black_box(a20.as_ref()), q20.as_ref()).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
