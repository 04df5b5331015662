//! care, dare and lqr at n = 6, 20, 50, 200 (m = n/3 inputs), the 6-state truck-seat lqr, and
//! the extended-pencil CARE (R with condition 10⁸) at n = 6, 20, 50.
use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use faer::Mat;
use lqcontrol::truck_seat::{Actuator, Seat, Weights};

#[path = "../tests/common/mod.rs"]
mod common;

struct Problem {
    a: Mat<f64>,
    b: Mat<f64>,
    q: Mat<f64>,
    r: Mat<f64>,
}

fn problem(n: usize) -> Problem {
    let mut rng = common::Rng::new(1000 + n as u64);
    let m = (n / 3).max(1);
    let a = rng.matrix(n, n);
    let a = Mat::from_fn(n, n, |i, j| a[(i, j)] / (n as f64).sqrt());
    let b = rng.matrix(n, m);
    let g = rng.matrix(n, n);
    let q = &g * g.transpose() + Mat::<f64>::identity(n, n);
    Problem {
        a,
        b,
        q,
        r: Mat::identity(m, m),
    }
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("riccati");
    g.sample_size(20);
    for n in [6usize, 20, 50, 200] {
        let p = problem(n);
        g.bench_with_input(BenchmarkId::new("care", n), &p, |bch, p| {
            bch.iter(|| {
                lqcontrol::care(
                    black_box(p.a.as_ref()),
                    p.b.as_ref(),
                    p.q.as_ref(),
                    p.r.as_ref(),
                )
                .unwrap()
            })
        });
        g.bench_with_input(BenchmarkId::new("dare", n), &p, |bch, p| {
            bch.iter(|| {
                lqcontrol::dare(
                    black_box(p.a.as_ref()),
                    p.b.as_ref(),
                    p.q.as_ref(),
                    p.r.as_ref(),
                )
                .unwrap()
            })
        });
        if n <= 50 {
            // The same data with R = diag(1, …, 10⁻⁸) (log-spaced): rcond(R) < 10⁻² sends the
            // CARE through the extended pencil and the real QZ.
            let m = p.r.nrows();
            let r_ill = Mat::from_fn(m, m, |i, j| {
                if i == j {
                    10f64.powf(-8.0 * i as f64 / (m.max(2) - 1) as f64)
                } else {
                    0.0
                }
            });
            g.bench_with_input(
                BenchmarkId::new("care_ill_conditioned_r", n),
                &(&p, r_ill),
                |bch, (p, r)| {
                    bch.iter(|| {
                        lqcontrol::care(
                            black_box(p.a.as_ref()),
                            p.b.as_ref(),
                            p.q.as_ref(),
                            r.as_ref(),
                        )
                        .unwrap()
                    })
                },
            );
        }
        let sys = lqcontrol::StateSpace::continuous(
            p.a.as_ref(),
            p.b.as_ref(),
            Mat::<f64>::identity(n, n).as_ref(),
            Mat::<f64>::zeros(n, p.b.ncols()).as_ref(),
        )
        .unwrap();
        let cost = lqcontrol::QuadraticCost::new(p.q.as_ref(), p.r.as_ref()).unwrap();
        g.bench_with_input(BenchmarkId::new("lqr", n), &(sys, cost), |bch, (s, c)| {
            bch.iter(|| lqcontrol::lqr(black_box(s), c).unwrap())
        });
    }
    let seat = Seat::table1()
        .with_actuator(Actuator::fitted_to_published_gains())
        .unwrap();
    let plant = seat.augmented_plant().unwrap().select_inputs(&[0]).unwrap();
    let cost = Weights::paper().cost().unwrap();
    g.bench_function("lqr/truck_seat_6", |bch| {
        bch.iter(|| lqcontrol::lqr(black_box(&plant), &cost).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
