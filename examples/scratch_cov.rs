use faer::mat;
use lqcontrol::*;
fn main() {
    for (z, w) in [(1e-2, 100.0), (1e-6, 100.0), (1e-8, 100.0), (1e-10, 1.0), (1e-12, 1e3), (0.5, 1e-6), (0.5, 1e6)] {
        let sys = StateSpace::continuous(mat![[0.0, 1.0], [-w * w, -2.0 * z * w]].as_ref(), mat![[0.0], [1.0]].as_ref(), mat![[1.0, 0.0], [0.0, 1.0]].as_ref(), mat![[0.0], [0.0]].as_ref()).unwrap();
        let exact = [1.0 / (4.0 * z * w * w * w), 1.0 / (4.0 * z * w)];
        match covar(&sys, mat![[1.0]].as_ref()) {
            Ok(c) => println!("z={z:e} w={w:e}: rel err x {:.1e} v {:.1e} cross {:e}", (c.state[(0,0)] - exact[0]).abs() / exact[0], (c.state[(1,1)] - exact[1]).abs() / exact[1], c.state[(0,1)]),
            Err(e) => println!("z={z:e} w={w:e}: {e}"),
        }
        let d = discretize::c2d(&sys, 1e-3, discretize::Discretization::Zoh).unwrap();
        match h2_norm(&d) { Ok(h) => println!("   discrete h2 {h:e}"), Err(e) => println!("   discrete h2 err {e}") }
    }
}
