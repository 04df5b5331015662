//! lqrd on the 6-state truck seat (Ts = 1 ms) and at n = 50; the lqrd + covar pipeline.
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use faer::Mat;
use lqcontrol::truck_seat::{Actuator, Seat, Weights};

#[path = "../tests/common/mod.rs"]
mod common;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("lqrd");
    g.sample_size(20);
    let seat = Seat::table1()
        .with_actuator(Actuator::fitted_to_published_gains())
        .unwrap();
    let aug = seat.augmented_plant().unwrap();
    let plant = aug.select_inputs(&[0]).unwrap();
    let noise = aug.select_inputs(&[1]).unwrap();
    let cost = Weights::paper().cost().unwrap();
    let w = faer::mat![[seat.floor.intensity]];
    g.bench_function("truck_seat_6", |b| {
        b.iter(|| lqcontrol::lqrd(black_box(&plant), &cost, 1e-3).unwrap())
    });
    g.bench_function("pipeline/truck_seat_6", |b| {
        b.iter(|| {
            let d = lqcontrol::lqrd(black_box(&plant), &cost, 1e-3).unwrap();
            let sampled = lqcontrol::sampled_noise(&noise, w.as_ref(), 1e-3).unwrap();
            let acl = &d.ad - &d.bd * &d.k;
            lqcontrol::dlyap(acl.as_ref(), sampled.qd.as_ref()).unwrap()
        })
    });
    let n = 50;
    let mut rng = common::Rng::new(50);
    let a = rng.matrix(n, n);
    let a = Mat::from_fn(n, n, |i, j| {
        a[(i, j)] / (n as f64).sqrt() - if i == j { 1.0 } else { 0.0 }
    });
    let b = rng.matrix(n, 5);
    let sys = lqcontrol::StateSpace::continuous(
        a.as_ref(),
        b.as_ref(),
        Mat::<f64>::identity(n, n).as_ref(),
        Mat::<f64>::zeros(n, 5).as_ref(),
    )
    .unwrap();
    let cost50 = lqcontrol::QuadraticCost::new(
        Mat::<f64>::identity(n, n).as_ref(),
        Mat::<f64>::identity(5, 5).as_ref(),
    )
    .unwrap();
    g.bench_function("random_50", |bch| {
        bch.iter(|| lqcontrol::lqrd(black_box(&sys), &cost50, 0.01).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
