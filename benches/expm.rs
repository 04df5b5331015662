//! expm at n = 6, 50, 200 (random matrices scaled to ‖A‖₂ ≈ 2).
use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use faer::Mat;

#[path = "../tests/common/mod.rs"]
mod common;

fn scaled(n: usize, seed: u64) -> Mat<f64> {
    let m = common::Rng::new(seed).matrix(n, n);
    let s = 2.0 / m.norm_l2() * (n as f64).sqrt();
    Mat::from_fn(n, n, |i, j| m[(i, j)] * s)
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("expm");
    for n in [6usize, 50, 200] {
        let a = scaled(n, n as u64);
        g.bench_with_input(BenchmarkId::from_parameter(n), &a, |b, a| {
            b.iter(|| lqcontrol::expm(black_box(a.as_ref())).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
