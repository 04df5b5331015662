//! Helpers shared by the integration tests: matrix literals, seeded random matrices, the reader of
//! the reference data, proptest configuration.
#![allow(dead_code)]

use faer::Mat;

/// A matrix from row slices.
pub fn mat(rows: &[&[f64]]) -> Mat<f64> {
    let r = rows.len();
    let c = if r == 0 { 0 } else { rows[0].len() };
    Mat::from_fn(r, c, |i, j| rows[i][j])
}

/// The n×n identity.
pub fn eye(n: usize) -> Mat<f64> {
    Mat::identity(n, n)
}

/// The diagonal matrix with diagonal `v`.
pub fn diag(v: &[f64]) -> Mat<f64> {
    Mat::from_fn(v.len(), v.len(), |i, j| if i == j { v[i] } else { 0.0 })
}

/// Relative Frobenius distance ‖a − b‖ / max(‖b‖, tiny).
pub fn rel_err(a: &Mat<f64>, b: &Mat<f64>) -> f64 {
    (a - b).norm_l2() / b.norm_l2().max(f64::MIN_POSITIVE)
}

/// Seeded random matrices from the crate's own fixed-stream generator
/// (`lqcontrol::simulate::GaussianSource`: xoshiro256** seeded by SplitMix64, Box–Muller).
pub struct Rng(lqcontrol::simulate::GaussianSource);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(lqcontrol::simulate::GaussianSource::new(seed))
    }
    /// Standard normal deviate.
    pub fn normal(&mut self) -> f64 {
        self.0.normal()
    }
    pub fn matrix(&mut self, r: usize, c: usize) -> Mat<f64> {
        Mat::from_fn(r, c, |_, _| self.0.normal())
    }
    /// A random n×n matrix shifted so that its spectral abscissa is −`margin`.
    pub fn stable_matrix(&mut self, n: usize, margin: f64) -> Mat<f64> {
        let m = self.matrix(n, n);
        let abscissa = spectral_abscissa(&m);
        Mat::from_fn(n, n, |i, j| {
            m[(i, j)] - if i == j { abscissa + margin } else { 0.0 }
        })
    }
}

/// The largest real part of the eigenvalues of `a` (from its real Schur form).
pub fn spectral_abscissa(a: &Mat<f64>) -> f64 {
    lqcontrol::linalg::schur::real_schur(a.as_ref())
        .unwrap()
        .eigenvalues()
        .iter()
        .map(|l| l.re)
        .fold(f64::MIN, f64::max)
}

/// Reads `tests/data/<file>` (the format of [`read_blocks`]).
pub fn read_reference(file: &str) -> std::collections::HashMap<String, Mat<f64>> {
    read_blocks(&format!(
        "{}/tests/data/{}",
        env!("CARGO_MANIFEST_DIR"),
        file
    ))
}

/// Reads a text file of matrix blocks: a header line "name rows cols", then `rows` lines of
/// `cols` numbers; blank lines and lines starting with '#' are skipped.
pub fn read_blocks(path: &str) -> std::collections::HashMap<String, Mat<f64>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let mut out = std::collections::HashMap::new();
    let mut lines = text
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'));
    while let Some(header) = lines.next() {
        let mut parts = header.split_whitespace();
        let name = parts.next().unwrap().to_string();
        let rows: usize = parts.next().unwrap().parse().unwrap();
        let cols: usize = parts.next().unwrap().parse().unwrap();
        let mut m = Mat::zeros(rows, cols);
        for i in 0..rows {
            let vals: Vec<f64> = lines
                .next()
                .unwrap()
                .split_whitespace()
                .map(|v| v.parse().unwrap())
                .collect();
            assert_eq!(vals.len(), cols, "{name} row {i}");
            for j in 0..cols {
                m[(i, j)] = vals[j];
            }
        }
        out.insert(name, m);
    }
    out
}

/// Appends `m` to `out` in the format of [`read_blocks`], each number in Rust's shortest
/// round-trip form (so the reader gets the same bits back).
pub fn write_block(out: &mut String, name: &str, m: &Mat<f64>) {
    use std::fmt::Write;
    writeln!(out, "{name} {} {}", m.nrows(), m.ncols()).unwrap();
    for i in 0..m.nrows() {
        let row: Vec<String> = (0..m.ncols()).map(|j| format!("{:e}", m[(i, j)])).collect();
        writeln!(out, "{}", row.join(" ")).unwrap();
    }
}

/// Proptest configuration: a fixed seed and algorithm (reproducible runs), no regression files.
pub fn proptest_config(cases: u32) -> proptest::test_runner::Config {
    proptest::test_runner::Config {
        cases,
        rng_algorithm: proptest::test_runner::RngAlgorithm::ChaCha,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_2026_1213),
        failure_persistence: None,
        ..proptest::test_runner::Config::default()
    }
}

/// Entrywise absolute value.
pub fn abs(m: &Mat<f64>) -> Mat<f64> {
    Mat::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)].abs())
}

/// The numbers of a SLICOT data file (Fortran `D` exponents), in reading order.
pub fn slicot_numbers(file: &str) -> Vec<f64> {
    let path = format!("{}/tests/data/slicot/{file}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    text.split_whitespace().map(fortran_real).collect()
}

/// A real as Fortran's list-directed input reads it: `1.5D+02`, `1.5E2`, and also `0.12317-02`
/// (a signed exponent without a letter, which BB012091.dat uses once).
fn fortran_real(token: &str) -> f64 {
    let t = token.replace(['D', 'd'], "e");
    let bare_exponent = t
        .char_indices()
        .skip(1)
        .find(|&(i, ch)| (ch == '+' || ch == '-') && !t[..i].ends_with(['e', 'E']));
    let t = match bare_exponent {
        Some((i, _)) => format!("{}e{}", &t[..i], &t[i..]),
        None => t,
    };
    t.parse()
        .unwrap_or_else(|e| panic!("{token:?} is not a Fortran real: {e}"))
}

/// Consecutive row-major matrices of the given shapes from a SLICOT data file.
pub fn slicot_matrices(file: &str, shapes: &[(usize, usize)]) -> Vec<Mat<f64>> {
    let numbers = slicot_numbers(file);
    let mut at = 0;
    let out = shapes
        .iter()
        .map(|&(r, c)| {
            let m = Mat::from_fn(r, c, |i, j| numbers[at + i * c + j]);
            at += r * c;
            m
        })
        .collect();
    assert_eq!(at, numbers.len(), "{file}: unread numbers");
    out
}
