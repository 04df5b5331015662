//! Small matrices that are block upper triangular after a permutation of their indices, and
//! the Lyapunov equation FᵀX + XF + C = 0 of such an F solved block by block.
//!
//! The closed loop of a plant with states its inputs do not reach — the shaping filter of a
//! disturbance, a reference model — has this structure exactly, whatever the gain: those
//! states' rows of A have zeros in the columns of the reached states, and their rows of B are
//! zero. A state-space model's structural decomposition (the structurally minimal realisation
//! of MATLAB's `sminreal` keeps the same pattern in mind) needs no tolerance: it is read off
//! the zero pattern ([`Split::reached`]) and changes no number, so nothing is lost by using
//! it, and a Riccati equation of such a plant splits into one of the reached states' order,
//! a Sylvester equation and a Lyapunov equation (`riccati::small`).
//!
//! With F = [[F₁₁, F₁₂], [0, F₂₂]] in the split's order, FᵀX + XF + C = 0 is
//! F₁₁ᵀX₁₁ + X₁₁F₁₁ + C₁₁ = 0, then F₁₁ᵀX₁₂ + X₁₂F₂₂ + (C₁₂ + X₁₁F₁₂) = 0, then
//! F₂₂ᵀX₂₂ + X₂₂F₂₂ + (C₂₂ + F₁₂ᵀX₁₂ + X₁₂ᵀF₁₂) = 0, and the Stein equation FᵀXF − X + C = 0
//! splits the same way ([`solve`]): Kronecker systems of n₁(n₁+1)/2, n₁n₂ and n₂(n₂+1)/2
//! unknowns instead of one of n(n+1)/2 — 21 unknowns become 10, 8 and 3 for the truck seat's
//! 4 + 2 states. Each block is solved by Gaussian elimination with partial pivoting (backward
//! stable for its linear system, as the full-order Kronecker solves in `small`); the blocks'
//! errors propagate forward as in any block back substitution, bounded by the conditioning of
//! the three operators, whose spectra are subsets of the whole operator's. (The three solves
//! are sequential, so the elimination's chain of dependent pivots is as long as the full
//! system's: the gain is in work, not in latency.)

// Index loops over run-time bounds within arrays of constant size (see `small.rs`).
#![allow(clippy::needless_range_loop)]

use super::small::{dot, is_finite, solve_by_elimination, unknown, zeros, Square};
#[cfg(test)]
use super::small::{mul, plus, tmul};

/// A partition of the indices 0..N into `first` and `rest` (each increasing) under which a
/// matrix vanishes in the rows `rest`, columns `first`: block upper triangular after the
/// permutation (first, rest).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Split<const N: usize> {
    order: [usize; N],
    first: usize,
}

impl<const N: usize> Split<N> {
    /// The states reached from the `driven` ones through the nonzero entries of `a` (column
    /// major: aⱼᵢ ≠ 0, or NaN, when state j drives state i) first, the others after; `None`
    /// unless both parts are nonempty. Then `a` vanishes in the rows of the unreached states,
    /// columns of the reached ones — by construction, not by a tolerance.
    #[inline(always)]
    pub fn reached(a: &Square<N>, driven: [bool; N]) -> Option<Self> {
        // Bit i of `drives[j]`: state j drives state i (aⱼᵢ ≠ 0, or NaN); N ≤ 64.
        const { assert!(N <= 64) };
        let mut drives = [0u64; N];
        for (mask, col) in drives.iter_mut().zip(a) {
            for (i, &v) in col.iter().enumerate() {
                *mask |= u64::from(v != 0.0) << i;
            }
        }
        let mut set = 0u64;
        for (i, &d) in driven.iter().enumerate() {
            set |= u64::from(d) << i;
        }
        // Each pass adds every state driven by one already reached: at most N passes. (Plain
        // loops: iterator adapters were left out of line in the dispatched kernels.)
        loop {
            let mut grown = set;
            for (j, &mask) in drives.iter().enumerate() {
                if set >> j & 1 == 1 {
                    grown |= mask;
                }
            }
            if grown == set {
                break;
            }
            set = grown;
        }
        let reached: [bool; N] = std::array::from_fn(|i| set >> i & 1 == 1);
        let first = reached.iter().filter(|&&r| r).count();
        if first == 0 || first == N {
            return None;
        }
        let mut order = [0; N];
        let reached_first = (0..N).filter(|&i| reached[i]);
        for (slot, i) in order
            .iter_mut()
            .zip(reached_first.chain((0..N).filter(|&i| !reached[i])))
        {
            *slot = i;
        }
        Some(Self { order, first })
    }

    /// The reached indices.
    #[inline(always)]
    pub fn first(&self) -> &[usize] {
        &self.order[..self.first]
    }

    /// The other indices.
    #[inline(always)]
    pub fn rest(&self) -> &[usize] {
        &self.order[self.first..]
    }
}

/// Which equation of F a solver is for.
#[derive(Clone, Copy, PartialEq, Debug)]
pub(crate) enum Equation {
    /// FᵀX + XF + C = 0.
    Continuous,
    /// FᵀXF − X + C = 0.
    Discrete,
}

impl Equation {
    /// The equation's operator at x: Fᵀx + xF, or FᵀxF (whole; the solves form only the
    /// blocks they read, [`Equation::plus_applied_on`]).
    #[cfg(test)]
    pub fn apply<const N: usize>(self, f: &Square<N>, x: &Square<N>) -> Square<N> {
        match self {
            Equation::Continuous => plus(&tmul(f, x), &mul(x, f)),
            Equation::Discrete => tmul(f, &mul(x, f)),
        }
    }

    /// C plus the operator at x (Fᵀx + xF, or FᵀxF) in the rows `rows` and columns `cols`
    /// only, the other entries zero: the right-hand side a block's solve reads, each entry
    /// summed as `small::mul` and `tmul` sum it in the whole products (the same bits), without
    /// the rest of them.
    #[inline(always)]
    pub fn plus_applied_on<const N: usize>(
        self,
        c: &Square<N>,
        (f, x): (&Square<N>, &Square<N>),
        (rows, cols): (&[usize], &[usize]),
    ) -> Square<N> {
        let mut out = zeros::<N>();
        for &j in cols {
            // Column j of xF, as `mul` forms it (FᵀxF reads it whole).
            let mut xf_j = [0.0; N];
            for k in 0..N {
                for i in 0..N {
                    xf_j[i] += x[k][i] * f[j][k];
                }
            }
            for &i in rows {
                let operator = match self {
                    Equation::Continuous => dot(&f[i], &x[j]) + xf_j[i],
                    Equation::Discrete => dot(&f[i], &xf_j),
                };
                out[j][i] = c[j][i] + operator;
            }
        }
        out
    }
}

/// The symmetric solution X of FᵀX + XF + C = 0 or FᵀXF − X + C = 0 (C symmetric) for an F
/// that vanishes in the rows `rest`, columns `first` of `split`, by blocks (see the module
/// documentation; for the discrete equation the right-hand sides are C₁₂ + F₁₁ᵀX₁₁F₁₂ and
/// C₂₂ + F₁₂ᵀX₁₁F₁₂ + F₁₂ᵀX₁₂F₂₂ + F₂₂ᵀX₁₂ᵀF₁₂): each block's right-hand side is C plus the
/// operator at the blocks already solved, the unsolved ones zero; K ≥ N(N+1)/2 bounds the
/// blocks' unknowns. `None` when a block's system is numerically singular (eigenvalues
/// λᵢ + λⱼ = 0, or λᵢλⱼ = 1) or the solution is not finite.
#[inline(always)]
pub(crate) fn solve<const N: usize, const K: usize>(
    equation: Equation,
    split: &Split<N>,
    f: &Square<N>,
    c: &Square<N>,
) -> Option<Square<N>> {
    debug_assert!(split
        .rest()
        .iter()
        .all(|&i| split.first().iter().all(|&j| f[j][i] == 0.0)));
    let (first, rest) = (split.first(), split.rest());
    let mut x = zeros::<N>();
    symmetric_block::<N, K>(equation, f, c, first, &mut x)?;
    let c12 = equation.plus_applied_on(c, (f, &x), (first, rest));
    coupling_block::<N, K>(equation, f, &c12, split, &mut x)?;
    let c22 = equation.plus_applied_on(c, (f, &x), (rest, rest));
    symmetric_block::<N, K>(equation, f, &c22, rest, &mut x)?;
    is_finite(&x).then_some(x)
}

/// The symmetric X on the indices `block` (p of them) with F_bbᵀX + XF_bb + C_bb = 0 or
/// F_bbᵀXF_bb − X + C_bb = 0, written into `x` at (block, block): the Kronecker system of
/// p(p+1)/2 ≤ K unknowns (`small::lyapunov`'s and `small::stein`'s on the block).
#[inline(always)]
pub(crate) fn symmetric_block<const N: usize, const K: usize>(
    equation: Equation,
    f: &Square<N>,
    c: &Square<N>,
    block: &[usize],
    x: &mut Square<N>,
) -> Option<()> {
    let p = block.len();
    let entry = |i: usize, j: usize| f[block[j]][block[i]];
    let mut m = [[0.0f64; K]; K]; // m[row][column]
    let mut rhs = [0.0f64; K];
    for b in 0..p {
        for a in 0..=b {
            let row = unknown(a, b);
            match equation {
                // (FᵀX + XF)ₐᵦ = Σₖ fₖₐ xₖᵦ + Σₖ xₐₖ fₖᵦ.
                Equation::Continuous => {
                    for k in 0..p {
                        m[row][unknown(k, b)] += entry(k, a);
                        m[row][unknown(a, k)] += entry(k, b);
                    }
                }
                // (FᵀXF)ₐᵦ = Σₖₗ fₖₐ xₖₗ fₗᵦ.
                Equation::Discrete => {
                    for l in 0..p {
                        for k in 0..p {
                            m[row][unknown(k, l)] += entry(k, a) * entry(l, b);
                        }
                    }
                    m[row][row] -= 1.0;
                }
            }
            rhs[row] = -c[block[b]][block[a]];
        }
    }
    solve_by_elimination(&mut m, &mut rhs, p * (p + 1) / 2)?;
    for b in 0..p {
        for a in 0..p {
            x[block[b]][block[a]] = rhs[unknown(a, b)];
        }
    }
    Some(())
}

/// X₁₂ (rows `first`, columns `rest`) with F₁₁ᵀX₁₂ + X₁₂F₂₂ + C₁₂ = 0 or
/// F₁₁ᵀX₁₂F₂₂ − X₁₂ + C₁₂ = 0, written into `x` with its transpose (X symmetric): the
/// Kronecker system of n₁n₂ ≤ K unknowns.
#[inline(always)]
pub(crate) fn coupling_block<const N: usize, const K: usize>(
    equation: Equation,
    f: &Square<N>,
    c: &Square<N>,
    split: &Split<N>,
    x: &mut Square<N>,
) -> Option<()> {
    let (first, rest) = (split.first(), split.rest());
    let (p, q) = (first.len(), rest.len());
    let f11 = |i: usize, j: usize| f[first[j]][first[i]];
    let f22 = |i: usize, j: usize| f[rest[j]][rest[i]];
    let mut m = [[0.0f64; K]; K];
    let mut rhs = [0.0f64; K];
    for b in 0..q {
        for a in 0..p {
            let row = a + p * b;
            match equation {
                // (F₁₁ᵀX₁₂)ₐᵦ = Σₖ fₖₐ xₖᵦ, (X₁₂F₂₂)ₐᵦ = Σₗ xₐₗ fₗᵦ.
                Equation::Continuous => {
                    for k in 0..p {
                        m[row][k + p * b] += f11(k, a);
                    }
                    for l in 0..q {
                        m[row][a + p * l] += f22(l, b);
                    }
                }
                // (F₁₁ᵀX₁₂F₂₂)ₐᵦ = Σₖₗ fₖₐ xₖₗ fₗᵦ.
                Equation::Discrete => {
                    for l in 0..q {
                        for k in 0..p {
                            m[row][k + p * l] += f11(k, a) * f22(l, b);
                        }
                    }
                    m[row][row] -= 1.0;
                }
            }
            rhs[row] = -c[rest[b]][first[a]];
        }
    }
    solve_by_elimination(&mut m, &mut rhs, p * q)?;
    for b in 0..q {
        for a in 0..p {
            let v = rhs[a + p * b];
            x[rest[b]][first[a]] = v;
            x[first[a]][rest[b]] = v;
        }
    }
    Some(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::small::{lyapunov as full_lyapunov, stein as full_stein};

    fn noise(i: usize, j: usize, seed: usize) -> f64 {
        let x = ((i * 7 + j * 13 + seed * 31) % 17) as f64 / 17.0;
        x - 0.5 + if i == j { -2.0 } else { 0.0 }
    }

    /// A 6×6 F with states 1 and 4 unreached from state 0 (F vanishes in their rows outside
    /// their own columns), and a symmetric C.
    fn structured() -> (Square<6>, Square<6>) {
        let mut f: Square<6> = std::array::from_fn(|j| std::array::from_fn(|i| noise(i, j, 1)));
        for j in [0, 2, 3, 5] {
            for i in [1, 4] {
                f[j][i] = 0.0;
            }
        }
        let c0: Square<6> = std::array::from_fn(|j| std::array::from_fn(|i| noise(i, j, 2)));
        let c = std::array::from_fn(|j| std::array::from_fn(|i| c0[j][i] + c0[i][j]));
        (f, c)
    }

    #[test]
    fn the_split_is_read_off_the_zero_pattern() {
        let (f, _) = structured();
        let mut driven = [false; 6];
        driven[0] = true;
        let split = Split::reached(&f, driven).unwrap();
        assert_eq!(split.first(), &[0, 2, 3, 5]);
        assert_eq!(split.rest(), &[1, 4]);
        // Every state driven, or none: no split.
        assert!(Split::reached(&f, [true; 6]).is_none());
        assert!(Split::reached(&f, [false; 6]).is_none());
        // A NaN counts as a connection: state 0 then drives state 1, and through it state 4.
        let mut g = f;
        g[0][1] = f64::NAN;
        assert!(Split::reached(&g, driven).is_none());
    }

    #[test]
    fn the_reached_states_are_the_closure_of_the_driven_ones() {
        // Against the closure pass by pass, entry by entry (the loop the bit masks replace).
        fn closure(a: &Square<8>, driven: [bool; 8]) -> [bool; 8] {
            let mut reached = driven;
            loop {
                let mut grew = false;
                for i in 0..8 {
                    if !reached[i] && (0..8).any(|j| reached[j] && a[j][i] != 0.0) {
                        reached[i] = true;
                        grew = true;
                    }
                }
                if !grew {
                    return reached;
                }
            }
        }
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for draw in 0..3000 {
            let density = 2 + next() % 14;
            let a: Square<8> = std::array::from_fn(|_| {
                std::array::from_fn(|_| match next() % density {
                    0 => 1.5,
                    1 if draw % 7 == 0 => f64::NAN,
                    _ => 0.0,
                })
            });
            let driven: [bool; 8] = std::array::from_fn(|_| next() % 4 == 0);
            let reached = closure(&a, driven);
            let count = reached.iter().filter(|&&r| r).count();
            match Split::reached(&a, driven) {
                None => assert!(count == 0 || count == 8, "draw {draw}"),
                Some(split) => {
                    let first: Vec<usize> = (0..8).filter(|&i| reached[i]).collect();
                    let rest: Vec<usize> = (0..8).filter(|&i| !reached[i]).collect();
                    assert_eq!((split.first(), split.rest()), (&first[..], &rest[..]));
                }
            }
        }
    }

    #[test]
    fn the_blockwise_solutions_are_the_full_kronecker_solutions() {
        let (f, c) = structured();
        let mut driven = [false; 6];
        driven[0] = true;
        let split = Split::reached(&f, driven).unwrap();
        // A Schur-stable F for the Stein equation (the same pattern).
        let fd = f.map(|col| col.map(|v| 0.2 * v));
        for (equation, f, full) in [
            (
                Equation::Continuous,
                f,
                full_lyapunov::<6, 21>(&f, &c).unwrap(),
            ),
            (
                Equation::Discrete,
                fd,
                full_stein::<6, 21>(&fd, &c).unwrap(),
            ),
        ] {
            let by_blocks = solve::<6, 21>(equation, &split, &f, &c).unwrap();
            let scale = full.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
            let operator = equation.apply(&f, &by_blocks);
            for j in 0..6 {
                for i in 0..6 {
                    assert!((by_blocks[j][i] - full[j][i]).abs() <= 1e-14 * scale);
                    assert_eq!(by_blocks[j][i], by_blocks[i][j]);
                    // The residual of the equation itself.
                    let own = if equation == Equation::Discrete {
                        -by_blocks[j][i]
                    } else {
                        0.0
                    };
                    let r = operator[j][i] + own + c[j][i];
                    assert!(r.abs() <= 1e-13 * scale, "{equation:?}: residual {r:e}");
                }
            }
        }
    }

    #[test]
    fn the_blocks_right_hand_sides_are_the_whole_operators_entries() {
        let (f, c) = structured();
        let x = f.map(|col| col.map(|v| 0.3 * v - 0.1));
        let (rows, cols) = ([0, 2, 5], [1, 2, 4]);
        for equation in [Equation::Continuous, Equation::Discrete] {
            let whole = plus(&c, &equation.apply(&f, &x));
            let on = equation.plus_applied_on(&c, (&f, &x), (&rows, &cols));
            for j in 0..6 {
                for i in 0..6 {
                    let expected = if rows.contains(&i) && cols.contains(&j) {
                        whole[j][i]
                    } else {
                        0.0
                    };
                    assert_eq!(
                        on[j][i].to_bits(),
                        expected.to_bits(),
                        "{equation:?} ({i}, {j})"
                    );
                }
            }
        }
    }

    #[test]
    fn a_singular_block_is_refused() {
        // The unreached block has eigenvalues ±1: its Lyapunov operator is singular.
        let (mut f, c) = structured();
        f[1][1] = 0.0;
        f[4][4] = 0.0;
        f[4][1] = 1.0;
        f[1][4] = 1.0;
        let mut driven = [false; 6];
        driven[0] = true;
        let split = Split::reached(&f, driven).unwrap();
        assert!(solve::<6, 21>(Equation::Continuous, &split, &f, &c).is_none());
        // … and its Stein operator too at ±1 (λᵢλⱼ = 1).
        assert!(solve::<6, 21>(Equation::Discrete, &split, &f, &c).is_none());
    }
}
