use faer::Mat;
fn check(name: &str, a: &Mat<f64>) {
    match lqcontrol::linalg::schur::real_schur(a.as_ref()) {
        Ok(s) => {
            let r = (&s.z * &s.t * s.z.transpose() - a).norm_l2() / a.norm_l2().max(1e-300);
            println!("{name}: ok, rel recon {r:.1e}");
        }
        Err(e) => println!("{name}: ERR {e}"),
    }
}
fn main() {
    for n in [3usize, 4, 10, 50] {
        let p = Mat::from_fn(n, n, |i, j| if i == (j + 1) % n { 1.0 } else { 0.0 });
        check(&format!("cyclic permutation {n}"), &p);
    }
    let n = 30;
    let c = Mat::from_fn(n, n, |i, j| {
        if i == 0 {
            -1.0
        } else if i == j + 1 {
            1.0
        } else {
            0.0
        }
    });
    check("companion of 1+z+..+z^30", &c);
    let w = Mat::from_fn(21, 21, |i, j| {
        if i == j {
            (i as f64 - 10.0).abs()
        } else if (i as i64 - j as i64).abs() == 1 {
            1.0
        } else {
            0.0
        }
    });
    check("Wilkinson W21+", &w);
    let g = Mat::from_fn(40, 40, |i, j| {
        if j + 1 >= i {
            1.0 / ((i + j + 1) as f64)
        } else {
            0.0
        }
    });
    check("Hessenberg Hilbert-like 40", &g);
    let z = Mat::<f64>::zeros(5, 5);
    check("zero 5", &z);
    let big = Mat::from_fn(6, 6, |i, j| 1e300 * ((i * 3 + j) % 5) as f64 - 2e300);
    check("huge entries", &big);
    let tiny = Mat::from_fn(6, 6, |i, j| 1e-300 * ((i * 3 + j) % 5) as f64);
    check("tiny entries", &tiny);
    let graded = Mat::from_fn(8, 8, |i, j| {
        10f64.powi(-(i as i32 + j as i32) * 2) * if (i + j) % 2 == 0 { 1.0 } else { -1.0 }
    });
    check("graded", &graded);
    // Hamiltonian with eigenvalues near the imaginary axis
    extra();
    let jordan = Mat::from_fn(6, 6, |i, j| {
        if i == j {
            1e-8
        } else if j == i + 1 {
            1.0
        } else {
            0.0
        }
    });
    check("near-Jordan", &jordan);
}
#[allow(dead_code)]
fn extra() {
    let int = Mat::from_fn(6, 6, |i, j| ((i * 3 + j) % 5) as f64 - 2.0);
    check("integer pattern", &int);
    let int2 = Mat::from_fn(6, 6, |i, j| ((i * 3 + j) % 5) as f64);
    check("integer pattern 2", &int2);
}
