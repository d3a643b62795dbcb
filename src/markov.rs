//! Exact finite Markov chains, independent of what their states mean: sparse rows of
//! exact transition probabilities, their closed communicating classes, and each class's
//! exact stationary law. The ring solver (`ring::solver`) and any other exact
//! chain (open chains, multi-velocity rules) build their rows and call these.
//!
//! # Method
//! Each closed class `C` has a unique stationary law `pi`: the solution of
//! `pi (P - I) = 0` on `C` with `sum pi = 1`. It is solved modulo word-size primes
//! (Gaussian elimination), combined by the Chinese remainder theorem, lifted to rationals
//! by rational reconstruction, and accepted only after the lifted vector is **verified
//! exactly** in integer arithmetic (`pi P = pi` on `C`, `sum pi = 1`): a wrong lift is
//! rejected and more primes are taken, so the result never depends on the primes being
//! "lucky", until the modulus passes Hadamard's bound on the law's numerators and
//! denominators (`LiftBound`), where the lift is certain: a failure there is an error
//! (rows that are not a stochastic kernel), not a longer search. This avoids the
//! coefficient growth of rational elimination. The elimination
//! is dense in the class size `s` (`O(s^3)` per prime).

use crate::error::Error;
use crate::kernel::DefaultWeight;
use crate::scalar::{Enclosure, Real};
#[cfg(feature = "mpfr")]
use rug::{Integer, Rational};

/// One row of a sparse kernel: `(target state index, probability)`, targets
/// increasing, probabilities summing to 1 (exact rationals under feature `mpfr`; proved
/// enclosures, [`Enclosure`], in pure Rust).
pub type Row<W = DefaultWeight> = Vec<(usize, W)>;

/// The closed communicating classes (strongly connected components with no edge
/// leaving), each as increasing state indices, ordered by their least state. Only the
/// sparsity pattern is read (an entry listed in a row is a positive probability).
pub fn closed_classes<W>(rows: &[Row<W>]) -> Vec<Vec<usize>> {
    let n = rows.len();
    // Tarjan's algorithm, iterative.
    let mut index = vec![usize::MAX; n];
    let mut low = vec![0usize; n];
    let mut on_stack = vec![false; n];
    let mut stack = Vec::new();
    let mut comp = vec![usize::MAX; n];
    let mut ncomp = 0;
    let mut counter = 0;
    for root in 0..n {
        if index[root] != usize::MAX {
            continue;
        }
        let mut call: Vec<(usize, usize)> = vec![(root, 0)];
        index[root] = counter;
        low[root] = counter;
        counter += 1;
        stack.push(root);
        on_stack[root] = true;
        while let Some(&(v, edge)) = call.last() {
            if edge < rows[v].len() {
                let w = rows[v][edge].0;
                call.last_mut().expect("non-empty").1 += 1;
                if index[w] == usize::MAX {
                    index[w] = counter;
                    low[w] = counter;
                    counter += 1;
                    stack.push(w);
                    on_stack[w] = true;
                    call.push((w, 0));
                } else if on_stack[w] {
                    low[v] = low[v].min(index[w]);
                }
            } else {
                call.pop();
                if let Some(&(u, _)) = call.last() {
                    low[u] = low[u].min(low[v]);
                }
                if low[v] == index[v] {
                    loop {
                        let w = stack.pop().expect("tarjan stack");
                        on_stack[w] = false;
                        comp[w] = ncomp;
                        if w == v {
                            break;
                        }
                    }
                    ncomp += 1;
                }
            }
        }
    }
    let mut closed = vec![true; ncomp];
    for (v, row) in rows.iter().enumerate() {
        if row.iter().any(|(w, _)| comp[*w] != comp[v]) {
            closed[comp[v]] = false;
        }
    }
    let mut out: Vec<Vec<usize>> = vec![Vec::new(); ncomp];
    for v in 0..n {
        if closed[comp[v]] {
            out[comp[v]].push(v);
        }
    }
    let mut out: Vec<Vec<usize>> = out.into_iter().filter(|c| !c.is_empty()).collect();
    out.sort();
    out
}

#[cfg(feature = "mpfr")]
fn mul_mod(a: u64, b: u64, m: u64) -> u64 {
    a * b % m
}

#[cfg(feature = "mpfr")]
fn pow_mod(mut a: u64, mut e: u64, m: u64) -> u64 {
    let mut r = 1;
    a %= m;
    while e > 0 {
        if e & 1 == 1 {
            r = mul_mod(r, a, m);
        }
        a = mul_mod(a, a, m);
        e >>= 1;
    }
    r
}

#[cfg(feature = "mpfr")]
/// Deterministic Miller-Rabin for 32-bit `n` (bases 2, 7, 61).
fn is_prime_u32(n: u64) -> bool {
    if n < 2 {
        return false;
    }
    for sp in [2u64, 3, 5, 7, 11, 13, 61] {
        if n.is_multiple_of(sp) {
            return n == sp;
        }
    }
    let (mut d, mut s) = (n - 1, 0);
    while d % 2 == 0 {
        d /= 2;
        s += 1;
    }
    'bases: for a in [2u64, 7, 61] {
        let mut x = pow_mod(a, d, n);
        if x == 1 || x == n - 1 {
            continue;
        }
        for _ in 1..s {
            x = mul_mod(x, x, n);
            if x == n - 1 {
                continue 'bases;
            }
        }
        return false;
    }
    true
}

#[cfg(feature = "mpfr")]
/// The primes below `2^31`, downward (a lift combines as many as [`LiftBound`] needs,
/// one per 30 bits of Hadamard's bound; about `5 10^7` lie between `2^30` and `2^31`).
fn primes() -> impl Iterator<Item = u64> {
    (2..1u64 << 31).rev().filter(|&n| is_prime_u32(n))
}

#[cfg(feature = "mpfr")]
fn reduce(q: &Rational, m: u64) -> Option<u64> {
    let d = q.denom().mod_u(m as u32) as u64;
    if d == 0 {
        return None;
    }
    let n = q.numer().mod_u(m as u32) as u64;
    Some(mul_mod(n, pow_mod(d, m - 2, m), m))
}

#[cfg(feature = "mpfr")]
/// `pi` on the class modulo the prime `m`, or `None` if a denominator vanishes or the
/// system is singular modulo `m`.
fn solve_mod(rows: &[Row], class: &[usize], local: &[usize], m: u64) -> Option<Vec<u64>> {
    let s = class.len();
    // a[j][i]: coefficient of pi_i in equation j; equation s-1 is sum pi = 1.
    let mut a = vec![vec![0u64; s + 1]; s];
    for (i, &v) in class.iter().enumerate() {
        a[s - 1][i] = 1;
        for (w, q) in &rows[v] {
            let j = local[*w];
            if j < s - 1 {
                a[j][i] = (a[j][i] + reduce(q, m)?) % m;
            }
        }
        if i < s - 1 {
            // P_ii - 1 modulo m.
            a[i][i] = if a[i][i] == 0 { m - 1 } else { a[i][i] - 1 };
        }
    }
    a[s - 1][s] = 1;
    for col in 0..s {
        let piv = (col..s).find(|&r| a[r][col] != 0)?;
        a.swap(col, piv);
        let inv = pow_mod(a[col][col], m - 2, m);
        for x in a[col][col..].iter_mut() {
            *x = mul_mod(*x, inv, m);
        }
        let pivot_row = a[col].clone();
        for (r, row) in a.iter_mut().enumerate() {
            if r == col || row[col] == 0 {
                continue;
            }
            let f = m - row[col];
            for (x, &y) in row[col..].iter_mut().zip(&pivot_row[col..]) {
                *x = (*x + f * y) % m;
            }
        }
    }
    Some(a.iter().map(|row| row[s]).collect())
}

#[cfg(feature = "mpfr")]
/// Rational reconstruction of `a mod big_m`: `r/t` with `|r|, t <= sqrt(big_m / 2)`.
fn reconstruct(a: &Integer, big_m: &Integer) -> Option<Rational> {
    let bound = Integer::from(big_m / 2u32).sqrt();
    let (mut r0, mut r1) = (big_m.clone(), a.clone());
    let (mut t0, mut t1) = (Integer::new(), Integer::from(1));
    while r1 > bound {
        let q = Integer::from(&r0 / &r1);
        let r2 = Integer::from(&r0 - &q * &r1);
        r0 = std::mem::replace(&mut r1, r2);
        let t2 = Integer::from(&t0 - &q * &t1);
        t0 = std::mem::replace(&mut t1, t2);
    }
    if t1 == 0 || Integer::from(t1.abs_ref()) > bound {
        return None;
    }
    Some(Rational::from((r1, t1)))
}

#[cfg(feature = "mpfr")]
/// Exact check of `pi P = pi` on the class and `sum pi = 1`, in integers.
fn verify(rows: &[Row], class: &[usize], local: &[usize], pi: &[Rational]) -> bool {
    if pi.iter().any(|x| *x < 0) {
        return false;
    }
    let mut d = Integer::from(1);
    for x in pi {
        d.lcm_mut(x.denom());
    }
    let mut e = Integer::from(1);
    for &v in class {
        for (_, q) in &rows[v] {
            e.lcm_mut(q.denom());
        }
    }
    let num: Vec<Integer> = pi
        .iter()
        .map(|x| x.numer() * Integer::from(&d / x.denom()))
        .collect();
    if num.iter().sum::<Integer>() != d {
        return false;
    }
    let mut acc = vec![Integer::new(); class.len()];
    for (i, &v) in class.iter().enumerate() {
        for (w, q) in &rows[v] {
            let j = local[*w];
            let m = q.numer() * Integer::from(&e / q.denom());
            acc[j] += &num[i] * m;
        }
    }
    acc.iter()
        .zip(&num)
        .all(|(a, n)| *a == Integer::from(n * &e))
}

#[cfg(feature = "mpfr")]
/// The exact stationary law of the closed class `class` (state indices into `rows`),
/// in the class's order: solved modulo word primes, combined by CRT, lifted by rational
/// reconstruction and verified exactly (see the module docs). Dense elimination
/// (`O(s^3)` per prime).
///
/// # Errors
/// [`Error::Unsupported`] when `class` is not closed (a state leaves it) or when no
/// verified lift was found (rows that are not a stochastic kernel).
pub fn stationary(rows: &[Row], class: &[usize]) -> Result<Vec<Rational>, Error> {
    lift(rows, class, solve_mod)
}

#[cfg(feature = "mpfr")]
/// [`stationary`] with a sparse solve modulo each prime (Wiedemann's method, below):
/// `O(s nnz)` per prime instead of `O(s^3)`, for large sparse classes (open chains:
/// 2^12 = 4096 states and more). The lifted law is verified exactly as for
/// [`stationary`], so the method's probabilistic steps can only cost time, never
/// correctness.
///
/// # Method
/// The system `A pi = e` (`A`: the equations `pi (P - I) = 0` with the last one replaced
/// by `sum pi = 1`) is solved modulo `m` from the sequence `a_k = u A^k e`,
/// `k < 2s` (`u` pseudo-random): Berlekamp-Massey gives its minimal recurrence
/// `f`, and `pi = -(1/f_0) sum_{k>=1} f_k A^{k-1} e`, accepted modulo `m` only if
/// `A pi = e` there (Wiedemann, IEEE Trans. Inf. Theory 32 (1986) 54).
///
/// # Errors
/// [`Error::Unsupported`] when `class` is not closed (a state leaves it) or when no
/// verified lift was found (rows that are not a stochastic kernel).
pub fn stationary_sparse(rows: &[Row], class: &[usize]) -> Result<Vec<Rational>, Error> {
    lift(rows, class, solve_mod_sparse)
}

#[cfg(feature = "mpfr")]
/// A solve of a class's law modulo one prime: `(rows, class, local index, prime)`.
type ModSolve = fn(&[Row], &[usize], &[usize], u64) -> Option<Vec<u64>>;

#[cfg(feature = "mpfr")]
/// What one [`lift`] cost: primes whose solve was combined, primes refused, and full
/// reconstructions tried (each one verified exactly).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct LiftCost {
    used: usize,
    refused: u64,
    attempts: usize,
}

#[cfg(feature = "mpfr")]
/// The CRT-and-reconstruction loop shared by the dense and sparse solves.
fn lift(rows: &[Row], class: &[usize], solve: ModSolve) -> Result<Vec<Rational>, Error> {
    lift_with_cost(rows, class, solve, &mut LiftCost::default())
}

#[cfg(feature = "mpfr")]
/// [`lift`], recording its [`LiftCost`] in `cost`.
fn lift_with_cost(
    rows: &[Row],
    class: &[usize],
    solve: ModSolve,
    cost: &mut LiftCost,
) -> Result<Vec<Rational>, Error> {
    let mut local = vec![usize::MAX; rows.len()];
    for (i, &v) in class.iter().enumerate() {
        local[v] = i;
    }
    if class.len() == 1 {
        return Ok(vec![Rational::from(1)]);
    }
    if let Some(v) = class
        .iter()
        .find(|&&v| rows[v].iter().any(|(w, _)| local[*w] == usize::MAX))
    {
        return Err(Error::Unsupported {
            reason: format!("state {v} leaves the class: it is not a closed class"),
        });
    }
    let bound = LiftBound::of(rows, class, &local);
    let mut residues: Vec<Integer> = vec![Integer::new(); class.len()];
    let mut modulus = Integer::from(1);
    let mut last_probe: Option<Rational> = None;
    for m in primes() {
        let Some(x) = solve(rows, class, &local, m) else {
            cost.refused += 1;
            if cost.refused > bound.max_skipped {
                break;
            }
            continue;
        };
        // CRT: residues <- residues + modulus ((x - residues) modulus^-1 mod m), with
        // `x - residues` as `xi + m - rm` in [1, 2m): below 2^32, so its product with the
        // inverse (< 2^31) stays below 2^63 and `mul_mod` reduces it.
        let inv = pow_mod(modulus.mod_u(m as u32) as u64, m - 2, m);
        for (r, &xi) in residues.iter_mut().zip(&x) {
            let rm = r.mod_u(m as u32) as u64;
            let k = mul_mod(xi + m - rm, inv, m);
            *r += Integer::from(&modulus * k);
        }
        modulus *= m;
        cost.used += 1;
        // Try the full lift (and its exact verification) once a probe component
        // reconstructs to the same fraction at two consecutive primes: far fewer primes
        // than a fixed schedule, and the verification still decides. Past the bound
        // the lift is certain, so a failed verification there ends the search.
        let sure = modulus.significant_bits() > bound.modulus_bits;
        let probe = reconstruct(&residues[0], &modulus);
        if sure || (cost.used >= 2 && probe.is_some() && probe == last_probe) {
            cost.attempts += 1;
            let lifted: Option<Vec<Rational>> =
                residues.iter().map(|r| reconstruct(r, &modulus)).collect();
            if let Some(pi) = lifted {
                if verify(rows, class, &local, &pi) {
                    return Ok(pi);
                }
            }
            if sure {
                break;
            }
        }
        last_probe = probe;
    }
    Err(Error::Unsupported {
        reason: format!(
            "the stationary law of a class of {} states was not reconstructed within the \
             Hadamard bound ({} primes used, {} refused): the rows are not a \
             stochastic kernel with a unique law on the class",
            class.len(),
            cost.used,
            cost.refused
        ),
    })
}

#[cfg(feature = "mpfr")]
/// When the lift of [`stationary`] is certain, by Cramer's rule and Hadamard's
/// inequality. Scale each equation `j` of the system `A pi = e` (see
/// [`stationary_sparse`]) by the lcm `D_j` of its denominators to integers `B`: then
/// `pi_i = det(B_i) / det(B)` (`B_i`: column `i` replaced by `e`, which shrinks no row),
/// so every component in lowest terms `n / d` has `n^2, d^2 <= H2 = prod_j ||B_j||^2 <
/// 2^b`, `b = sum_j bits(||B_j||^2)`. `reconstruct` modulo an odd `M` returns every
/// fraction with `|n|, d <= sqrt(M / 2)`, so a modulus of more than `b + 2` bits (`M >=
/// 2^(b+2) > 4 H2`) recovers `pi` exactly, and the verification must pass.
///
/// A prime is refused (the solve returns `None`) when it divides a denominator (at most
/// `bits(prod D'_j) / 30` primes above `2^30`, `D'_j` the lcm of all of equation `j`'s
/// denominators) or `det(B)` (at most `bits(H2) / 60`), or when Wiedemann's random
/// projection fails (probability about `2 s / m < 2^-10` per prime): 32 more refusals are
/// allowed for that.
struct LiftBound {
    /// `b + 2`: the lift is certain once the modulus has more bits than this.
    modulus_bits: u32,
    /// The most refused primes a stochastic kernel can cause.
    max_skipped: u64,
}

#[cfg(feature = "mpfr")]
impl LiftBound {
    fn of(rows: &[Row], class: &[usize], local: &[usize]) -> LiftBound {
        let s = class.len();
        // D_j over every entry of column j of P (the denominators `reduce` reads).
        let mut den = vec![Integer::from(1); s];
        for &v in class {
            for (w, q) in &rows[v] {
                den[local[*w]].lcm_mut(q.denom());
            }
        }
        // ||B_j||^2 for the equations j < s - 1: D_j (P_ij - delta_ij) over i; the last
        // equation is sum pi = 1, norm^2 = s.
        let mut norm2 = vec![Integer::new(); s - 1];
        let mut diagonal = vec![false; s - 1];
        for (i, &v) in class.iter().enumerate() {
            for (w, q) in &rows[v] {
                let j = local[*w];
                if j < s - 1 {
                    let a = if j == i {
                        diagonal[j] = true;
                        Rational::from(q - 1u32)
                    } else {
                        q.clone()
                    };
                    let b = a.numer() * Integer::from(&den[j] / a.denom());
                    norm2[j] += Integer::from(b.square_ref());
                }
            }
        }
        let mut bits = u64::from(Integer::from(s).significant_bits());
        for (j, n2) in norm2.iter_mut().enumerate() {
            if !diagonal[j] {
                // P_jj = 0: the entry -1, times D_j.
                *n2 += Integer::from(den[j].square_ref());
            }
            bits += u64::from(n2.significant_bits());
        }
        let den_bits: u64 = den.iter().map(|d| u64::from(d.significant_bits())).sum();
        LiftBound {
            modulus_bits: u32::try_from(bits + 2).unwrap_or(u32::MAX),
            max_skipped: (den_bits + bits / 2) / 30 + 1 + 32,
        }
    }
}

#[cfg(feature = "mpfr")]
/// The columns of `A` (see [`stationary_sparse`]) modulo `m`: for local equation `j < s-1`,
/// the pairs `(i, P_ij - delta_ij)`; equation `s - 1` (all ones) is implicit.
fn columns_mod(
    rows: &[Row],
    class: &[usize],
    local: &[usize],
    m: u64,
) -> Option<Vec<Vec<(u32, u64)>>> {
    let s = class.len();
    let mut cols: Vec<Vec<(u32, u64)>> = vec![Vec::new(); s - 1];
    for (i, &v) in class.iter().enumerate() {
        let mut diag = m - 1;
        for (w, q) in &rows[v] {
            let j = local[*w];
            let r = reduce(q, m)?;
            if j == i {
                diag = (diag + r) % m;
            } else if j < s - 1 {
                cols[j].push((i as u32, r));
            }
        }
        if i < s - 1 {
            cols[i].push((i as u32, diag));
        }
    }
    Some(cols)
}

#[cfg(feature = "mpfr")]
/// `y = A x` modulo `m`: each product of two residues is below `2^62`, and their sums
/// are carried in `u128` (no overflow below `2^66` terms) and reduced once.
fn apply_mod(cols: &[Vec<(u32, u64)>], x: &[u64], y: &mut [u64], m: u64) {
    let m128 = u128::from(m);
    for (yj, col) in y.iter_mut().zip(cols) {
        let acc: u128 = col
            .iter()
            .map(|&(i, a)| u128::from(a * x[i as usize]))
            .sum();
        *yj = (acc % m128) as u64;
    }
    let total: u128 = x.iter().map(|&xi| u128::from(xi)).sum();
    *y.last_mut().expect("s >= 2") = (total % m128) as u64;
}

#[cfg(feature = "mpfr")]
/// Berlekamp-Massey over `Z/m`: the shortest `c` (`c_0 = 1`) with
/// `sum_{i=0}^{L} c_i a_{n-i} = 0` for every `n >= L`.
fn berlekamp_massey(a: &[u64], m: u64) -> Vec<u64> {
    let (mut c, mut b) = (vec![1u64], vec![1u64]);
    let (mut len, mut shift, mut last) = (0usize, 1usize, 1u64);
    for n in 0..a.len() {
        let d = ((a[n] as u128 + (1..=len).map(|i| (c[i] * a[n - i]) as u128).sum::<u128>())
            % m as u128) as u64;
        if d == 0 {
            shift += 1;
            continue;
        }
        let coef = mul_mod(d, pow_mod(last, m - 2, m), m);
        let old = c.clone();
        c.resize(c.len().max(b.len() + shift), 0);
        for (i, &bi) in b.iter().enumerate() {
            c[i + shift] = (c[i + shift] + m - mul_mod(coef, bi, m)) % m;
        }
        if 2 * len <= n {
            len = n + 1 - len;
            b = old;
            last = d;
            shift = 1;
        } else {
            shift += 1;
        }
    }
    c.resize(len + 1, 0);
    c
}

#[cfg(feature = "mpfr")]
/// `pi` on the class modulo `m` by Wiedemann's method (see [`stationary_sparse`]), or
/// `None` when it fails modulo this prime.
fn solve_mod_sparse(rows: &[Row], class: &[usize], local: &[usize], m: u64) -> Option<Vec<u64>> {
    let s = class.len();
    if s == 1 {
        return Some(vec![1]);
    }
    let cols = columns_mod(rows, class, local, m)?;
    let mut e = vec![0u64; s];
    e[s - 1] = 1;
    // A pseudo-random projection (any u works with high probability; the result is
    // checked below and the lift is verified exactly).
    let u: Vec<u64> = (0..s as u64)
        .map(|i| crate::lattice::splitmix64(m ^ (i << 32)) % m)
        .collect();
    let mut seq = Vec::with_capacity(2 * s);
    let (mut v, mut w) = (e.clone(), vec![0u64; s]);
    for _ in 0..2 * s {
        let dot = (u.iter().zip(&v).map(|(a, b)| (a * b) as u128).sum::<u128>() % m as u128) as u64;
        seq.push(dot);
        apply_mod(&cols, &v, &mut w, m);
        std::mem::swap(&mut v, &mut w);
    }
    let c = berlekamp_massey(&seq, m);
    let len = c.len() - 1;
    // f(z) = sum_k f_k z^k with f_k = c_{len-k}.
    let f0 = c[len];
    // f_0 = 0 gives no solution from f. (len = 0, an all-zero sequence, has f_0 = c_0 = 1
    // and gives x = 0 below, which the final check refuses.)
    if f0 == 0 {
        return None;
    }
    let mut x = vec![0u64; s];
    // x = sum_{k=1..len} f_k A^(k-1) e, with v = A^(k-1) e.
    let mut v = e.clone();
    for k in 1..=len {
        if k > 1 {
            apply_mod(&cols, &v, &mut w, m);
            std::mem::swap(&mut v, &mut w);
        }
        let fk = c[len - k];
        for (xi, &vi) in x.iter_mut().zip(&v) {
            *xi = (*xi + fk * vi) % m;
        }
    }
    let scale = m - pow_mod(f0, m - 2, m);
    for xi in x.iter_mut() {
        *xi = mul_mod(*xi, scale, m);
    }
    apply_mod(&cols, &x, &mut w, m);
    (w == e).then_some(x)
}

/// One row of a kernel with a reward on each transition: `(target, reward, probability)`,
/// the rewards and probabilities in any [`Real`] type.
pub type RewardRow<T> = Vec<(usize, T, T)>;

/// The law of an additive functional `S_T = sum_{t=1..T} h(X_{t-1}, X_t)` of an
/// irreducible finite Markov chain started from its stationary law `pi`: see
/// [`additive_functional`].
#[derive(Clone, Debug, PartialEq)]
pub struct AdditiveFunctional<T> {
    /// The number of steps `T`.
    pub steps: u64,
    /// `mu = E h` per step (so `E S_T = T mu`).
    pub mean_rate: T,
    /// `Var S_T` at this `T`, exactly (finite `T`, not only the rate).
    pub variance: T,
    /// The asymptotic variance rate `lim Var S_T / T`.
    pub variance_rate: T,
    /// The same rate from the eigenvalue perturbation series (equal to
    /// [`AdditiveFunctional::variance_rate`] exactly in exact arithmetic: a cross-check).
    pub second_cumulant_rate: T,
    /// The asymptotic third-cumulant rate `lim kappa_3(S_T) / T`.
    pub third_cumulant_rate: T,
    /// The asymptotic fourth-cumulant rate `lim kappa_4(S_T) / T`.
    pub fourth_cumulant_rate: T,
    /// The power `j` whose `P^j z1` stood in for `P^T z1` in [`AdditiveFunctional::variance`]
    /// (the cost: `j` sparse products): `T` itself, or the first `j < T` at which the
    /// iterate was exactly constant or, checked at multiples of 64, its spread had fallen
    /// to `1e-40` of the initial one ([`additive_functional`]).
    pub power_used: u64,
}

/// Dense LU factorisation (partial pivoting on the nearest-`f64` magnitude, among pivots
/// whose sign is known to be non-zero) of an `s x s` matrix, solved in place.
struct Lu<T> {
    a: Vec<Vec<T>>,
    perm: Vec<usize>,
}

impl<T: Real> Lu<T> {
    fn new(mut a: Vec<Vec<T>>) -> Result<Lu<T>, Error> {
        let s = a.len();
        let mut perm: Vec<usize> = (0..s).collect();
        for col in 0..s {
            let piv = (col..s)
                .filter(|&r| matches!(a[r][col].sign(), Some(o) if o != core::cmp::Ordering::Equal))
                .max_by(|&x, &y| {
                    a[x][col]
                        .to_f64_approx()
                        .abs()
                        .total_cmp(&a[y][col].to_f64_approx().abs())
                })
                .ok_or_else(|| Error::Unsupported {
                    reason: "the fundamental matrix is singular (a chain that is not irreducible?)"
                        .into(),
                })?;
            a.swap(col, piv);
            perm.swap(col, piv);
            let pivot = a[col][col].clone();
            for r in col + 1..s {
                if a[r][col].is_exact_zero() {
                    continue;
                }
                let f = a[r][col].clone() / &pivot;
                let (top, bottom) = a.split_at_mut(r);
                let (pivot_row, row) = (&top[col], &mut bottom[0]);
                for (x, y) in row[col + 1..].iter_mut().zip(&pivot_row[col + 1..]) {
                    let d = f.clone() * y;
                    *x = x.clone() - d;
                }
                row[col] = f;
            }
        }
        Ok(Lu { a, perm })
    }

    fn solve(&self, b: &[T]) -> Vec<T> {
        let s = b.len();
        let mut x: Vec<T> = self.perm.iter().map(|&i| b[i].clone()).collect();
        for r in 0..s {
            for k in 0..r {
                let d = self.a[r][k].clone() * &x[k];
                x[r] = x[r].clone() - d;
            }
        }
        for r in (0..s).rev() {
            for k in r + 1..s {
                let d = self.a[r][k].clone() * &x[k];
                x[r] = x[r].clone() - d;
            }
            x[r] = x[r].clone() / &self.a[r][r];
        }
        x
    }
}

/// The mean, the exact finite-`T` variance and the asymptotic cumulant rates (orders 2 to
/// 4) of the additive functional `S_T = sum_{t=1..T} h(X_{t-1}, X_t)` of an irreducible
/// chain (`rows`, local indices `0..s`, rewards `h`) started from its stationary law `pi`.
/// Generic over the scalar: with [`crate::scalar::Exact`] every figure is an exact
/// rational; with `f64` it is fast.
///
/// # Formula
/// With `g(x) = sum_y P(x,y) h(x,y)`, `mu = pi g`, `v0 = sum_x pi(x) sum_y P(x,y) h^2 - mu^2`,
/// `a(y) = sum_x pi(x) P(x,y) h(x,y)` and the fundamental matrix `Z = (I - P + 1 pi)^-1`
/// (Kemeny and Snell, *Finite Markov Chains*, 1960, ch. 4), `z0 = Z (g - mu)`, `z1 = Z z0`
/// (so `pi z0 = pi z1 = 0` and `(I - P) z_{k+1} = z_k`), summing the covariances
/// `Cov(h_1, h_{1+k}) = a P^{k-1} (g - mu)` exactly gives
///
/// `Var S_T = T v0 + 2 a [(T - 1) z0 - P z1 + P^T z1]`,
///
/// valid for every `T >= 1` and periodic chains too (`T = 1`: `v0`). The rate is
/// `sigma^2 = v0 + 2 a z0`. The cumulant rates are `k! [s^k] log lambda(s)`, `lambda(s)` the
/// Perron eigenvalue of the tilted kernel `P(x,y) e^{s h(x,y)}`, from Rayleigh-Schrodinger
/// perturbation: `r_0 = 1`, `lambda_k = pi sum_{j=1..k} A_j r_{k-j}`,
/// `r_k = Z (sum_{j=1..k} A_j r_{k-j} - sum_{j=1..k} lambda_j r_{k-j})` with
/// `A_j = P h^j / j!`; the order-2 rate equals `sigma^2` above (a cross-check in the tests).
///
/// `P^T z1` is computed by `T` sparse products, stopping early once the iterate is
/// exactly constant (then every later one is the same) or its spread `max - min` has
/// fallen below `1e-40` of the initial spread (it tends to the constant `pi z1 = 0` for an
/// aperiodic chain; the neglected part of `Var S_T` is then below `1e-40 * 2 mu T`
/// relative to `|z1|`, under the resolution of every type but `Exact`, for which the
/// finite-`T` term is exact only when `T` is reached or the iterate is exactly constant).
///
/// # Errors
/// [`Error::Data`] for `steps = 0` or rows and `pi` of different lengths;
/// [`Error::Unsupported`] when the fundamental matrix is singular (the chain is not
/// irreducible).
pub fn additive_functional<T: Real>(
    rows: &[RewardRow<T>],
    pi: &[T],
    steps: u64,
) -> Result<AdditiveFunctional<T>, Error> {
    let s = rows.len();
    if steps == 0 || s == 0 || pi.len() != s {
        return Err(Error::Data {
            reason: format!(
                "additive functional: {s} rows, {} stationary weights, T = {steps} (need T >= 1 and equal lengths)",
                pi.len()
            ),
        });
    }
    let zero = pi[0].zero_like();
    let one = pi[0].one_like();
    // A_j r for a vector r: sum_y P(x,y) h^j / j! r(y).
    let apply = |j: u32, r: &[T]| -> Vec<T> {
        rows.iter()
            .map(|row| {
                let mut acc = zero.clone();
                for (y, h, q) in row {
                    let mut w = q.clone();
                    for i in 1..=j {
                        w = w * h / &zero.int(i as i32);
                    }
                    acc = acc + w * &r[*y];
                }
                acc
            })
            .collect()
    };
    let dot = |u: &[T], v: &[T]| -> T {
        u.iter()
            .zip(v)
            .fold(zero.clone(), |acc, (a, b)| acc + a.clone() * b)
    };
    // M = I - P + 1 pi.
    let mut m: Vec<Vec<T>> = (0..s)
        .map(|x| {
            (0..s)
                .map(|y| {
                    if x == y {
                        one.clone() + &pi[y]
                    } else {
                        pi[y].clone()
                    }
                })
                .collect()
        })
        .collect();
    for (x, row) in rows.iter().enumerate() {
        for (y, _, q) in row {
            m[x][*y] = m[x][*y].clone() - q;
        }
    }
    let lu = Lu::new(m)?;
    let ones = vec![one.clone(); s];
    let g = apply(1, &ones);
    let mu = dot(pi, &g);
    let g2 = apply(2, &ones);
    // v0 = E h^2 - mu^2 (A_2 carries 1/2).
    let v0 = dot(pi, &g2) * &zero.int(2) - mu.clone() * &mu;
    let gbar: Vec<T> = g.iter().map(|x| x.clone() - &mu).collect();
    let z0 = lu.solve(&gbar);
    let z1 = lu.solve(&z0);
    // a(y) = sum_x pi(x) P(x,y) h(x,y).
    let mut a = vec![zero.clone(); s];
    for (x, row) in rows.iter().enumerate() {
        for (y, h, q) in row {
            a[*y] = a[*y].clone() + pi[x].clone() * q * h;
        }
    }
    let step = |v: &[T]| -> Vec<T> {
        rows.iter()
            .map(|row| {
                row.iter()
                    .fold(zero.clone(), |acc, (y, _, q)| acc + q.clone() * &v[*y])
            })
            .collect()
    };
    let spread = |v: &[T]| -> T {
        let mut lo = v[0].clone();
        let mut hi = v[0].clone();
        for x in &v[1..] {
            lo = lo.min(x.clone());
            hi = hi.max(x.clone());
        }
        hi - lo
    };
    let pz1 = step(&z1);
    let mut pt = pz1.clone();
    let initial = spread(&z1).to_f64_approx().abs();
    let mut power_used = 1;
    while power_used < steps {
        let sp = spread(&pt);
        if sp.is_exact_zero()
            || (power_used % 64 == 0 && sp.to_f64_approx().abs() <= 1e-40 * initial)
        {
            break;
        }
        pt = step(&pt);
        power_used += 1;
    }
    let t = zero.f64_like(steps as f64);
    let two = zero.int(2);
    let bracket: Vec<T> = (0..s)
        .map(|x| (t.clone() - &one) * &z0[x] - &pz1[x] + &pt[x])
        .collect();
    let variance = t.clone() * &v0 + two.clone() * dot(&a, &bracket);
    let variance_rate = v0.clone() + two.clone() * dot(&a, &z0);
    // Perturbation series of the Perron eigenvalue, orders 1..4.
    let mut r: Vec<Vec<T>> = vec![ones];
    let mut lambda: Vec<T> = vec![one.clone()];
    for k in 1..=4usize {
        let mut rhs = vec![zero.clone(); s];
        for j in 1..=k {
            let ar = apply(j as u32, &r[k - j]);
            for x in 0..s {
                rhs[x] = rhs[x].clone() + &ar[x];
            }
        }
        let lk = dot(pi, &rhs);
        lambda.push(lk);
        for j in 1..=k {
            for x in 0..s {
                rhs[x] = rhs[x].clone() - lambda[j].clone() * &r[k - j][x];
            }
        }
        r.push(lu.solve(&rhs));
    }
    let (l1, l2, l3, l4) = (&lambda[1], &lambda[2], &lambda[3], &lambda[4]);
    let c2 = (l2.clone() - l1.clone() * l1 / &two) * &two;
    let c3 = (l3.clone() - l1.clone() * l2 + l1.clone() * l1 * l1 / &zero.int(3)) * &zero.int(6);
    let c4 = (l4.clone() - (l2.clone() * l2 / &two + l1.clone() * l3) + l1.clone() * l1 * l2
        - l1.clone() * l1 * l1 * l1 / &zero.int(4))
        * &zero.int(24);
    Ok(AdditiveFunctional {
        steps,
        mean_rate: mu,
        variance,
        variance_rate,
        second_cumulant_rate: c2,
        third_cumulant_rate: c3,
        fourth_cumulant_rate: c4,
        power_used,
    })
}

/// A proved enclosure of `pi h = sum_i pi_i h_i`, `pi` the stationary law of a closed class
/// whose kernel rows are enclosed (`rows`, [`Enclosure`]) and `h` enclosed values per
/// state of the class (in class order), in pure Rust.
///
/// # Method and proof
/// With `M = I - P` on the class (`s` states) and `B` = `M` with its last column replaced
/// by ones, the stationary law is the unique row vector with `pi B = e_s^T` (`pi M = 0`
/// and `pi 1 = 1`; `B` is non-singular because the class is irreducible). Take any vector
/// `y` (here: `B y = h` solved approximately in `f64` by LU with partial pivoting on the
/// midpoints) and its residual `r = h - B y`. Then exactly
/// `pi h = pi (B y + r) = y_s + pi r`, and since `pi` is a probability vector,
/// `pi r` lies in `[min_i r_i, max_i r_i]`. The residual is evaluated in interval
/// arithmetic with outward rounding over every `P` in the enclosed rows (and every `h` in
/// its enclosure), so `[y_s + min r_lo, y_s + max r_hi]` contains `pi h` for the true
/// kernel: a proof that needs no condition number, no error analysis of the solve and no
/// bound on an inverse. Its width is about the solve's residual, `s u ||B|| ||y||`
/// (`u = 2^-53`), measured with every result. (A state reduction in interval arithmetic,
/// Grassmann-Taksar-Heyman, was tried first: subtraction-free, but its interval widths
/// grow geometrically with the eliminations, to `1e-5` relative at `C(10, 5)` states.)
///
/// # Errors
/// [`Error::Unsupported`] when a row leaves the class or the LU factorisation meets a
/// zero pivot (not an irreducible class); [`Error::Data`] for `h` of the wrong length.
pub fn stationary_functional(
    rows: &[Row<Enclosure>],
    class: &[usize],
    h: &[Enclosure],
) -> Result<Enclosure, Error> {
    let sys = ClassSystem::new(rows, class)?;
    if h.len() != class.len() {
        return Err(Error::Data {
            reason: format!("{} values for a class of {} states", h.len(), class.len()),
        });
    }
    let (lo, hi) = sys.functional(h);
    Ok(Enclosure::from_range(lo.max(0.0), hi.max(lo.max(0.0))))
}

/// A proved enclosure of each `pi_k` of a closed class ([`stationary_functional`] with
/// `h = e_k`, the factorisation shared): absolute width about `s u ||B|| ||y||`, so tiny
/// probabilities are enclosed loosely (relative), never wrongly.
///
/// # Errors
/// As [`stationary_functional`].
pub fn stationary_enclosure(
    rows: &[Row<Enclosure>],
    class: &[usize],
) -> Result<Vec<Enclosure>, Error> {
    let sys = ClassSystem::new(rows, class)?;
    let s = class.len();
    let zero = Enclosure::point(0.0);
    let one = Enclosure::point(1.0);
    Ok((0..s)
        .map(|k| {
            let h: Vec<Enclosure> = (0..s).map(|i| if i == k { one } else { zero }).collect();
            let (lo, hi) = sys.functional(&h);
            let lo = lo.clamp(0.0, 1.0);
            Enclosure::from_range(lo, hi.clamp(lo, 1.0))
        })
        .collect())
}

/// The class's rows in local indices and the LU factorisation of the midpoint `B`.
struct ClassSystem {
    /// Row `i`: `(local j, P_ij)`, the class's own states only.
    local_rows: Vec<Vec<(usize, Enclosure)>>,
    lu: Lu<f64>,
}

#[inline]
fn dn(x: f64) -> f64 {
    x.next_down()
}

#[inline]
fn upw(x: f64) -> f64 {
    x.next_up()
}

impl ClassSystem {
    fn new(rows: &[Row<Enclosure>], class: &[usize]) -> Result<ClassSystem, Error> {
        let s = class.len();
        let mut local = vec![usize::MAX; rows.len()];
        for (k, &i) in class.iter().enumerate() {
            local[i] = k;
        }
        let mut local_rows = Vec::with_capacity(s);
        let mut b = vec![vec![0.0f64; s]; s];
        for (k, &i) in class.iter().enumerate() {
            let mut row = Vec::with_capacity(rows[i].len());
            for (j, w) in &rows[i] {
                let lj = local[*j];
                if lj == usize::MAX {
                    return Err(Error::Unsupported {
                        reason: format!("state {i} leaves its class (to {j}): not a closed class"),
                    });
                }
                row.push((lj, *w));
                if lj + 1 < s {
                    b[k][lj] -= w.mid();
                }
            }
            if k + 1 < s {
                b[k][k] += 1.0;
            }
            b[k][s - 1] = 1.0;
            local_rows.push(row);
        }
        Ok(ClassSystem {
            local_rows,
            lu: Lu::new(b)?,
        })
    }

    /// `[lo, hi]` containing `pi h` (the method of [`stationary_functional`]).
    fn functional(&self, h: &[Enclosure]) -> (f64, f64) {
        let s = h.len();
        let mid: Vec<f64> = h.iter().map(Enclosure::mid).collect();
        let y = self.lu.solve(&mid);
        let last = y[s - 1];
        let (mut rmin, mut rmax) = (f64::INFINITY, f64::NEG_INFINITY);
        for (i, row) in self.local_rows.iter().enumerate() {
            // r_i = h_i - (B y)_i = h_i - y_i [i < s-1] - y_{s-1} + sum_{j < s-1} P_ij y_j.
            let (mut lo, mut hi) = (h[i].lo(), h[i].hi());
            if i + 1 < s {
                lo = dn(lo - y[i]);
                hi = upw(hi - y[i]);
            }
            lo = dn(lo - last);
            hi = upw(hi - last);
            for (j, w) in row {
                if *j + 1 == s {
                    continue;
                }
                let yj = y[*j];
                let (a, b) = if yj >= 0.0 {
                    (w.lo() * yj, w.hi() * yj)
                } else {
                    (w.hi() * yj, w.lo() * yj)
                };
                lo = dn(lo + dn(a));
                hi = upw(hi + upw(b));
            }
            rmin = rmin.min(lo);
            rmax = rmax.max(hi);
        }
        (dn(last + rmin), upw(last + rmax))
    }
}

#[cfg(test)]
mod pure_tests {
    use super::*;

    #[test]
    fn an_additive_functional_needs_a_step_a_state_and_one_weight_per_state() {
        // One state that stays, reward 1 per step: mean 1, variance 0. Each refusal
        // names what it counted.
        let rows: Vec<RewardRow<f64>> = vec![vec![(0, 1.0, 1.0)]];
        let af = additive_functional(&rows, &[1.0], 3).unwrap();
        assert_eq!((af.steps, af.mean_rate, af.variance), (3, 1.0, 0.0));
        let e = additive_functional(&rows, &[1.0], 0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("1 rows, 1 stationary weights, T = 0"), "{e}");
        let e = additive_functional::<f64>(&[], &[], 3)
            .unwrap_err()
            .to_string();
        assert!(e.contains("0 rows, 0 stationary weights, T = 3"), "{e}");
        let e = additive_functional(&rows, &[0.5, 0.5], 3)
            .unwrap_err()
            .to_string();
        assert!(e.contains("1 rows, 2 stationary weights, T = 3"), "{e}");
    }

    /// A symmetric two-state chain that flips with probability 1/5 (second eigenvalue
    /// `lambda = 3/5`), reward `h` for each step that lands in state 1; `pi = (1/2, 1/2)`.
    /// `S_T` counts `h` per visit of state 1, so `Cov = h^2 lambda^k / 4` at lag `k` and
    /// `Var S_T = h^2 (T / 4 + (1/2) sum_{k=1}^{T-1} (T - k) lambda^k)`, which tends to
    /// `h^2 (T - 15/8)` (`sigma^2 = 1/4 + (1/2) lambda / (1 - lambda) = 1`, the offset
    /// `(1/2) lambda / (1 - lambda)^2 = 15/8`). `z1 = h (-15/8, 15/8)` (antisymmetric, the
    /// eigenvector of `lambda`), so the spread of `P^j z1` is `(15/4) h lambda^j`.
    pub(super) fn flip_chain<T: Real>(flip: T, h: T) -> Vec<RewardRow<T>> {
        let (zero, stay) = (flip.zero_like(), flip.one_like() - &flip);
        vec![
            vec![
                (0, zero.clone(), stay.clone()),
                (1, h.clone(), flip.clone()),
            ],
            vec![(0, zero, flip), (1, h, stay)],
        ]
    }

    #[test]
    fn the_finite_t_term_stops_where_the_iterate_has_settled() {
        // flip_chain with h = 100 in f64. In exact arithmetic the products stop at j = 192
        // (tests::the_finite_t_variance_is_exact_until_the_iterate_settles); in f64, z1
        // carries a rounding-sized constant part pi z1, which every product keeps while
        // the part along lambda decays below half its ulp: the iterate becomes exactly
        // constant, no later than the spread test would stop it.
        let rows = flip_chain(0.2, 100.0);
        let t = 1_000_000u64;
        let af = additive_functional(&rows, &[0.5, 0.5], t).unwrap();
        assert!(
            af.power_used > 64 && af.power_used <= 192,
            "{}",
            af.power_used
        );
        let want = 1e4 * (t as f64 - 15.0 / 8.0);
        assert!(
            (af.variance - want).abs() <= 1e-12 * want,
            "{} vs {want}",
            af.variance
        );
        // Below 64 steps the iterate is never tested against the spread: all of them.
        let af = additive_functional(&rows, &[0.5, 0.5], 63).unwrap();
        assert_eq!(af.power_used, 63);
        let af = additive_functional(&rows, &[0.5, 0.5], 1).unwrap();
        assert_eq!(af.power_used, 1);
        // Independent steps (equal rows): z1 = 0, so P z1 is exactly constant at once.
        let row = vec![(0, 0.0, 0.5), (1, 1.0, 0.5)];
        let af = additive_functional(&[row.clone(), row], &[0.5, 0.5], 1_000_000).unwrap();
        assert_eq!((af.power_used, af.variance), (1, 250_000.0));
    }

    #[test]
    fn a_functional_is_enclosed_and_needs_one_value_per_state() {
        // The chain staying 1/2, moving 1/2 from either state: pi = (1/2, 1/2), so the
        // functional of the values 1 and 3 is 2, within an absolute width about
        // s u ||B|| ||y|| (its docs).
        let half = Enclosure::ratio(1, 2);
        let rows: Vec<Row<Enclosure>> = vec![vec![(0, half), (1, half)]; 2];
        let h = [Enclosure::point(1.0), Enclosure::point(3.0)];
        let e = stationary_functional(&rows, &[0, 1], &h).unwrap();
        assert!(
            e.lo() <= 2.0 && 2.0 <= e.hi() && e.hi() - e.lo() < 1e-14,
            "{e}"
        );
        let err = stationary_functional(&rows, &[0, 1], &h[..1]).unwrap_err();
        assert!(
            err.to_string().contains("1 values for a class of 2 states"),
            "{err}"
        );
    }

    #[test]
    fn wide_rows_give_an_enclosure_of_every_law_they_admit() {
        // Both off-diagonal moves enclosed by [1/4, 3/4] (and the stays likewise): every
        // kernel with P01 = a, P10 = b in that range is admitted, and pi0 = b / (a + b)
        // takes every value of [1/4, 3/4] (a, b at the corners, by hand). The proof
        // evaluates the residual over the whole boxes, so each enclosure must hold them.
        let wide = Enclosure::from_range(0.25, 0.75);
        let rows: Vec<Row<Enclosure>> = vec![vec![(0, wide), (1, wide)]; 2];
        let pi = stationary_enclosure(&rows, &[0, 1]).unwrap();
        for (a, b) in [(0.25, 0.25), (0.25, 0.75), (0.75, 0.25), (0.75, 0.75)] {
            let pi0: f64 = b / (a + b);
            assert!(pi[0].lo() <= pi0 && pi0 <= pi[0].hi(), "{a} {b}: {}", pi[0]);
            assert!(
                pi[1].lo() <= 1.0 - pi0 && 1.0 - pi0 <= pi[1].hi(),
                "{a} {b}: {}",
                pi[1]
            );
        }
    }

    #[test]
    fn the_verified_solve_encloses_a_birth_death_law() {
        // A birth-death chain on 0..=4 with up 1/3, down 2/3 (reflecting): its law is
        // proportional to (1/2)^k (detailed balance, by hand): 16/31, 8/31, 4/31, ...
        let up = Enclosure::ratio(1, 3);
        let down = Enclosure::ratio(2, 3);
        let rows: Vec<Row<Enclosure>> = (0..5usize)
            .map(|k| {
                let mut r = Vec::new();
                if k > 0 {
                    r.push((k - 1, down));
                }
                r.push((
                    k,
                    if k == 0 {
                        down
                    } else if k == 4 {
                        up
                    } else {
                        Enclosure::point(0.0)
                    },
                ));
                if k < 4 {
                    r.push((k + 1, up));
                }
                r.retain(|(_, w)| !w.is_zero());
                r
            })
            .collect();
        assert_eq!(closed_classes(&rows), vec![vec![0, 1, 2, 3, 4]]);
        let pi = stationary_enclosure(&rows, &[0, 1, 2, 3, 4]).unwrap();
        assert_eq!(pi.len(), 5);
        for (k, x) in pi.iter().enumerate() {
            let exact = f64::from(16u32 >> k) / 31.0;
            assert!(x.lo() <= exact * (1.0 + 1e-15) && exact * (1.0 - 1e-15) <= x.hi());
            // Absolute width about s u ||B|| ||y|| (stationary_enclosure's docs).
            assert!(x.hi() - x.lo() < 1e-14, "{k}: {x}");
        }
    }
}

#[cfg(all(test, feature = "mpfr"))]
mod tests {
    use super::*;
    use crate::scalar::Exact;
    use rug::ops::Pow;

    use crate::scalar::ratio as q;

    /// A 3-state aperiodic chain with rewards on transitions (not a function of one state
    /// only), and its exact stationary law (from [`stationary`], verified exactly there).
    fn chain() -> (Vec<RewardRow<Exact>>, Vec<Exact>) {
        let rows = vec![
            vec![
                (0, q(0, 1), q(1, 2)),
                (1, q(1, 1), q(1, 3)),
                (2, q(2, 1), q(1, 6)),
            ],
            vec![(0, q(1, 1), q(1, 4)), (2, q(0, 1), q(3, 4))],
            vec![(0, q(3, 1), q(2, 5)), (1, q(1, 1), q(3, 5))],
        ];
        let pi = stationary_of(&rows);
        (rows, pi)
    }

    fn stationary_of(rows: &[RewardRow<Exact>]) -> Vec<Exact> {
        let plain: Vec<Row> = rows
            .iter()
            .map(|r| {
                r.iter()
                    .map(|(y, _, p)| (*y, p.as_rational().unwrap().clone()))
                    .collect()
            })
            .collect();
        let class: Vec<usize> = (0..rows.len()).collect();
        stationary(&plain, &class)
            .unwrap()
            .into_iter()
            .map(Exact::new)
            .collect()
    }

    /// E[S_T^k], k = 0..=4, by exact forward recursion over the joint law of (X_t, S_t)
    /// moments: `F_k(t+1)(y) = sum_x P(x,y) sum_j C(k,j) h^{k-j} F_j(t)(x)`.
    fn raw_moments(rows: &[RewardRow<Exact>], pi: &[Exact], t: u64) -> [Rational; 5] {
        let s = rows.len();
        let r = |e: &Exact| e.as_rational().unwrap().clone();
        let mut f: Vec<Vec<Rational>> = vec![vec![Rational::new(); s]; 5];
        for x in 0..s {
            f[0][x] = r(&pi[x]);
        }
        let binom = [
            [1, 0, 0, 0, 0],
            [1, 1, 0, 0, 0],
            [1, 2, 1, 0, 0],
            [1, 3, 3, 1, 0],
            [1, 4, 6, 4, 1],
        ];
        for _ in 0..t {
            let mut g: Vec<Vec<Rational>> = vec![vec![Rational::new(); s]; 5];
            for (x, row) in rows.iter().enumerate() {
                for (y, h, p) in row {
                    let (h, p) = (r(h), r(p));
                    for k in 0..5 {
                        let mut acc = Rational::new();
                        for j in 0..=k {
                            let hp = h.clone().pow((k - j) as i32);
                            acc += Rational::from(&hp * &f[j][x]) * binom[k][j];
                        }
                        g[k][*y] += acc * &p;
                    }
                }
            }
            f = g;
        }
        core::array::from_fn(|k| f[k].iter().sum::<Rational>())
    }

    /// `(kappa_2, kappa_3, kappa_4)` from the raw moments: `kappa_3 = mu_3` and
    /// `kappa_4 = mu_4 - 3 mu_2^2`, with the central moments `mu_k` expanded binomially.
    fn cumulants(m: &[Rational; 5]) -> (Rational, Rational, Rational) {
        let mean = m[1].clone();
        let c2 = &m[2] - Rational::from(&mean * &mean);
        // central moments
        let mu2 = c2.clone();
        let m3c = m[3].clone() - Rational::from(&mean * &m[2]) * 3 + 2 * mean.clone().pow(3);
        let m4c = m[4].clone() - Rational::from(&mean * &m[3]) * 4
            + (6 * Rational::from(&mean * &mean) * &m[2])
            - (3 * mean.clone().pow(4));
        let k4 = m4c - (3 * Rational::from(&mu2 * &mu2));
        (c2, m3c, k4)
    }

    #[test]
    fn finite_t_variance_is_exact_against_the_forward_recursion() {
        let (rows, pi) = chain();
        for t in [1u64, 2, 3, 7, 20] {
            let af = additive_functional(&rows, &pi, t).unwrap();
            let (var, _, _) = cumulants(&raw_moments(&rows, &pi, t));
            assert_eq!(af.variance.as_rational().unwrap(), &var, "T = {t}");
        }
    }

    #[test]
    fn cumulant_rates_agree_with_the_increments_of_the_exact_cumulants() {
        let (rows, pi) = chain();
        let af = additive_functional(&rows, &pi, 1).unwrap();
        // Two formulas for the variance rate, exactly equal.
        assert_eq!(af.variance_rate, af.second_cumulant_rate);
        // kappa_k(S_{T+1}) - kappa_k(S_T) -> rate, geometrically (second eigenvalue of P
        // is about 0.65 in modulus here: the increment at T = 40 is still 6e-9 off, at T = 120 below 1e-12).
        let (v40, t40, k40) = cumulants(&raw_moments(&rows, &pi, 120));
        let (v41, t41, k41) = cumulants(&raw_moments(&rows, &pi, 121));
        let inc_v = Rational::from(&v41 - &v40).to_f64();
        let inc_t = Rational::from(&t41 - &t40).to_f64();
        let inc_k = Rational::from(&k41 - &k40).to_f64();
        assert!(
            (inc_v - af.variance_rate.to_f64_approx()).abs() < 1e-10,
            "{inc_v} vs {}",
            af.variance_rate.to_f64_approx()
        );
        let c3 = af.third_cumulant_rate.to_f64_approx();
        assert!(
            (inc_t - c3).abs() < 1e-9 * c3.abs().max(1.0),
            "{inc_t} vs {c3}"
        );
        let c4 = af.fourth_cumulant_rate.to_f64_approx();
        assert!(
            (inc_k - c4).abs() < 1e-9 * c4.abs().max(1.0),
            "{inc_k} vs {c4}"
        );
    }

    #[test]
    fn the_finite_t_variance_is_exact_until_the_iterate_settles() {
        // pure_tests::flip_chain in exact arithmetic, h = 100. At T = 100 no test of the
        // spread stops the products (the one at j = 64 sees (3/5)^64, about 6e-15), so
        // Var S_T is the exact sum of the covariances (its docs).
        let rows = super::pure_tests::flip_chain(q(1, 5), q(100, 1));
        let pi = [q(1, 2), q(1, 2)];
        let lambda = r(3, 5);
        let t = 100u64;
        let lags: Rational = (1..t)
            .map(|k| Rational::from(t - k) * lambda.clone().pow(k as u32))
            .sum();
        let want = (Rational::from((t, 4)) + lags / 2) * 10_000;
        let af = additive_functional(&rows, &pi, t).unwrap();
        assert_eq!(
            (af.power_used, af.variance.as_rational().unwrap()),
            (t, &want)
        );
        // At T = 10^6: the spread of P^j z1 is 375 (3/5)^j, below 1e-40 of the initial
        // 375 from j = 181 on (40 / log10(5/3) = 180.3), tested at multiples of 64: the
        // products stop at j = 192 (a test against 1e-40 / 375 instead would wait to 256,
        // a test at every j stop at 181). Var S_T = 10^4 (T - 15/8)
        // but for the neglected (3/5)^T-sized terms and the part P^192 z1 - P^T z1 of
        // 375 (3/5)^192, below 10^-40 of the variance. The iterate's values are opposite
        // (z1 antisymmetric), so a spread read as max + min would stop at once.
        let t = 1_000_000u64;
        let af = additive_functional(&rows, &pi, t).unwrap();
        assert_eq!(af.power_used, 192);
        let want: Rational = (Rational::from(t) - r(15, 8)) * 10_000;
        let off = Rational::from(af.variance.as_rational().unwrap() - &want).abs();
        assert!(off < want.clone() * r(1, 10).pow(40), "{}", off.to_f64());
    }

    #[test]
    fn independent_steps_give_the_cumulants_of_one_step() {
        // Every row the same: i.i.d. Bernoulli(1/3) rewards. kappa_2 = 2/9,
        // kappa_4 = q(1-q)(1 - 6q(1-q)) = (2/9)(1 - 4/3) = -2/27 per step.
        let row = vec![(0, q(0, 1), q(2, 3)), (1, q(1, 1), q(1, 3))];
        let rows = vec![row.clone(), row];
        let pi = vec![q(2, 3), q(1, 3)];
        let af = additive_functional(&rows, &pi, 5).unwrap();
        assert_eq!(af.variance, q(10, 9));
        assert_eq!(af.variance_rate, q(2, 9));
        // kappa_3 = q(1-q)(1-2q) = (2/9)(1/3).
        assert_eq!(af.third_cumulant_rate, q(2, 27));
        assert_eq!(af.fourth_cumulant_rate, q(-2, 27));
        // The same in f64.
        let rows64: Vec<RewardRow<f64>> = rows
            .iter()
            .map(|r| {
                r.iter()
                    .map(|(y, h, p)| (*y, h.to_f64_approx(), p.to_f64_approx()))
                    .collect()
            })
            .collect();
        let af64 = additive_functional(&rows64, &[2.0 / 3.0, 1.0 / 3.0], 5).unwrap();
        assert!((af64.variance - 10.0 / 9.0).abs() < 1e-14);
    }

    /// The exact rational `n / d` (the module's `q` gives an `Exact`).
    fn r(n: i64, d: i64) -> Rational {
        Rational::from((n, d))
    }

    #[test]
    fn the_lift_bound_is_hadamards_and_holds() {
        // P = [[1/2, 1/2], [1/3, 2/3]]: pi = (2/5, 3/5). The equations scaled to
        // integers (D_0 = lcm(2, 3) = 6): B = [[6 (1/2 - 1), 6 (1/3)], [1, 1]] =
        // [[-3, 2], [1, 1]], det B = -5, H2 = (9 + 4) 2 = 26 >= 25 (nearly tight).
        // b = bits(13) + bits(2) = 6, so the lift is certain past 8 bits; the refusals:
        // (bits(6) + bits(6) + 6 / 2) / 30 + 1 + 32 = 33.
        let rows: Vec<Row> = vec![
            vec![(0, r(1, 2)), (1, r(1, 2))],
            vec![(0, r(1, 3)), (1, r(2, 3))],
        ];
        let bound = LiftBound::of(&rows, &[0, 1], &[0, 1]);
        assert_eq!((bound.modulus_bits, bound.max_skipped), (8, 33));
        assert_eq!(stationary(&rows, &[0, 1]).unwrap(), vec![r(2, 5), r(3, 5)]);
        assert_eq!(
            stationary_sparse(&rows, &[0, 1]).unwrap(),
            vec![r(2, 5), r(3, 5)]
        );
        // A state without a self-loop has the diagonal entry -1 (D = 1 here):
        // P = [[0, 1], [1/2, 1/2]], B = [[-1, 1/2 2], [1, 1]] = [[-2, 1], [1, 1]] with
        // D_0 = 2: H2 = 5 2 = 10, b = 3 + 2.
        let rows: Vec<Row> = vec![vec![(1, r(1, 1))], vec![(0, r(1, 2)), (1, r(1, 2))]];
        assert_eq!(LiftBound::of(&rows, &[0, 1], &[0, 1]).modulus_bits, 7);
        assert_eq!(stationary(&rows, &[0, 1]).unwrap(), vec![r(1, 3), r(2, 3)]);
        // A self-loop whose `P_jj - 1` differs from `P_jj` in size: P = [[1/3, 2/3],
        // [1/2, 1/2]], D_0 = 6, B = [[6 (1/3 - 1), 6 (1/2)], [1, 1]] = [[-4, 3], [1, 1]],
        // det B = -7, H2 = 25 2 = 50 >= 49; b = bits(25) + bits(2) = 7, refusals (3 + 3 +
        // 7 / 2) / 30 + 33 = 33; pi = (3/7, 4/7).
        let rows: Vec<Row> = vec![
            vec![(0, r(1, 3)), (1, r(2, 3))],
            vec![(0, r(1, 2)), (1, r(1, 2))],
        ];
        let bound = LiftBound::of(&rows, &[0, 1], &[0, 1]);
        assert_eq!((bound.modulus_bits, bound.max_skipped), (9, 33));
        assert_eq!(stationary(&rows, &[0, 1]).unwrap(), vec![r(3, 7), r(4, 7)]);
        // No self-loop and D_0 = 1: P = [[0, 1], [1, 0]], B = [[-1, 1], [1, 1]], det B =
        // -2, H2 = 2 2 = 4 (tight); b = bits(2) + bits(2) = 4.
        let rows: Vec<Row> = vec![vec![(1, r(1, 1))], vec![(0, r(1, 1))]];
        assert_eq!(LiftBound::of(&rows, &[0, 1], &[0, 1]).modulus_bits, 6);
        assert_eq!(stationary(&rows, &[0, 1]).unwrap(), vec![r(1, 2), r(1, 2)]);
    }

    /// [`lift_with_cost`] of the dense and the sparse solve, with their costs.
    fn lift_both(rows: &[Row], class: &[usize]) -> Vec<(Result<Vec<Rational>, Error>, LiftCost)> {
        [solve_mod as ModSolve, solve_mod_sparse]
            .into_iter()
            .map(|solve| {
                let mut cost = LiftCost::default();
                (lift_with_cost(rows, class, solve, &mut cost), cost)
            })
            .collect()
    }

    /// Both solves of the 2-state class `rows` fail, at the cost `want`, which the error
    /// message reports too.
    fn assert_both_fail_at(rows: &[Row], want: LiftCost) {
        for (pi, cost) in lift_both(rows, &[0, 1]) {
            let e = pi.unwrap_err().to_string();
            let counts = format!("({} primes used, {} refused)", want.used, want.refused);
            assert!(e.contains(&counts), "{e}");
            assert_eq!(cost, want);
        }
    }

    #[test]
    fn the_lift_tries_a_full_reconstruction_once_the_probe_repeats() {
        // Birth-death chain on 16 states, up 1/3, down 1/2 (the rest stays): pi_i is
        // proportional to (2/3)^i, pi_i = 3^(15-i) 2^i / d, d = 3^16 - 2^16 = 42981185
        // (26 bits), every component in lowest terms over d. Reconstruction needs
        // sqrt(M / 2) >= d (Wang), so M > 2 d^2 (52 bits): one prime of 31 bits is too
        // few, two are enough. The probe is first right at 2 primes and repeats at the
        // 3rd: exactly one full reconstruction, at 3 primes, before the Hadamard bound
        // (95 bits) would force one at the 4th.
        let s = 16;
        let rows: Vec<Row> = (0..s)
            .map(|i| {
                let mut row = Vec::new();
                let mut stay = r(1, 1);
                if i > 0 {
                    row.push((i - 1, r(1, 2)));
                    stay -= r(1, 2);
                }
                if i + 1 < s {
                    row.push((i + 1, r(1, 3)));
                    stay -= r(1, 3);
                }
                row.push((i, stay));
                row
            })
            .collect();
        let class: Vec<usize> = (0..s).collect();
        let d = Integer::from(3u32).pow(16) - Integer::from(2u32).pow(16);
        let want: Vec<Rational> = (0..s as u32)
            .map(|i| {
                let n = Integer::from(3u32).pow(15 - i) * Integer::from(2u32).pow(i);
                Rational::from((n, d.clone()))
            })
            .collect();
        // Every column's lcm is 6 (1/2, 1/3, 1/6, 2/3), so the refusals allowed are
        // (16 bits(6) + 93 / 2) / 30 + 33 = (48 + 46) / 30 + 33 = 36 (b = 93).
        let bound = LiftBound::of(&rows, &class, &class);
        assert_eq!((bound.modulus_bits, bound.max_skipped), (95, 36));
        for (pi, cost) in lift_both(&rows, &class) {
            assert_eq!(pi.unwrap(), want);
            assert_eq!(
                cost,
                LiftCost {
                    used: 3,
                    refused: 0,
                    attempts: 1
                }
            );
        }
        // A law of small height, (2/5, 3/5): its Hadamard bound, 8 bits (above), makes
        // the first prime certain, so one prime and one reconstruction.
        let rows: Vec<Row> = vec![
            vec![(0, r(1, 2)), (1, r(1, 2))],
            vec![(0, r(1, 3)), (1, r(2, 3))],
        ];
        for (pi, cost) in lift_both(&rows, &[0, 1]) {
            assert_eq!(pi.unwrap(), vec![r(2, 5), r(3, 5)]);
            assert_eq!((cost.used, cost.attempts), (1, 1));
        }
    }

    #[test]
    fn a_lift_that_cannot_verify_stops_exactly_at_the_hadamard_bound() {
        // Row 0 sums to 2007/10007 + 1/2 != 1. D_0 = 10007, B = [[-8000, 5000], [1, 1]]:
        // ||B_0||^2 = 89 10^6 (27 bits), b = 27 + bits(2) = 29, so the lift is certain
        // only past 31 bits. The first prime, 2^31 - 1, has exactly 31 bits: not enough.
        // The second is: A pi = e has the solution (5/13, 8/13), which fails the dropped
        // equation, so the error comes with exactly 2 primes used and one full
        // reconstruction tried.
        let rows: Vec<Row> = vec![
            vec![(0, r(2007, 10007)), (1, r(1, 2))],
            vec![(0, r(5000, 10007)), (1, r(5007, 10007))],
        ];
        assert_eq!(LiftBound::of(&rows, &[0, 1], &[0, 1]).modulus_bits, 31);
        assert_eq!(primes().next(), Some((1 << 31) - 1));
        assert_both_fail_at(
            &rows,
            LiftCost {
                used: 2,
                refused: 0,
                attempts: 1,
            },
        );
    }

    #[test]
    fn the_sparse_columns_are_the_residues_of_p_minus_i() {
        // P = [[1/3, 2/3], [1/2, 1/2]]: the one equation j = 0 has the coefficients
        // P_00 - 1 = -2/3 and P_10 = 1/2, each as its residue in [0, m) (apply_mod's
        // products stay below 2^62 only for reduced entries).
        let rows: Vec<Row> = vec![
            vec![(0, r(1, 3)), (1, r(2, 3))],
            vec![(0, r(1, 2)), (1, r(1, 2))],
        ];
        for m in primes().take(3) {
            let cols = columns_mod(&rows, &[0, 1], &[0, 1], m).unwrap();
            let want = vec![vec![
                (0, reduce(&r(-2, 3), m).unwrap()),
                (1, reduce(&r(1, 2), m).unwrap()),
            ]];
            assert_eq!(cols, want);
            assert!(cols[0].iter().all(|&(_, a)| a < m));
        }
    }

    #[test]
    fn the_sparse_solve_reduces_long_columns_and_agrees_with_the_dense_one() {
        // A dense class of 24 states, P_ij = (1 + (i + j) mod 24) / 300: every row and
        // every column sums to 1 (the weights are a permutation of 1..=24, whose sum is
        // 300), so pi is uniform, 1/24. Each column of A has 24 residues of size about m,
        // whose products with the iterate sum far past 2^64: without an exact sum,
        // Wiedemann's iteration fails its check and every prime is refused.
        let s = 24usize;
        let rows: Vec<Row> = (0..s)
            .map(|i| {
                (0..s)
                    .map(|j| (j, r(1 + ((i + j) % s) as i64, 300)))
                    .collect()
            })
            .collect();
        let class: Vec<usize> = (0..s).collect();
        for (pi, cost) in lift_both(&rows, &class) {
            assert_eq!(pi.unwrap(), vec![r(1, 24); s]);
            assert_eq!(cost.refused, 0);
        }
    }

    /// The linear complexity of `a` over `Z/m` by brute force: the least `l` for which
    /// some `c_1..c_l` give `a_n + sum_i c_i a_(n-i) = 0 (mod m)` for every `n >= l`.
    fn linear_complexity(a: &[u64], m: u64) -> usize {
        (0..=a.len())
            .find(|&l| {
                (0..m.pow(l as u32)).any(|code| {
                    let c: Vec<u64> = (0..l).map(|i| code / m.pow(i as u32) % m).collect();
                    (l..a.len()).all(|n| {
                        (a[n] + (1..=l).map(|i| c[i - 1] * a[n - i]).sum::<u64>()).is_multiple_of(m)
                    })
                })
            })
            .expect("l = len(a) always fits")
    }

    #[test]
    fn berlekamp_massey_finds_the_shortest_recurrence_of_every_short_sequence() {
        // Every sequence of length 8 over Z/3 (6561 of them; a small field makes the zero
        // discrepancies in mid-sequence, which a prime near 2^31 almost never shows):
        // the result is reduced, starts with 1, annihilates the sequence, and its
        // length is the linear complexity found by brute force.
        let (m, n) = (3u64, 8usize);
        for code in 0..m.pow(n as u32) {
            let a: Vec<u64> = (0..n).map(|i| code / m.pow(i as u32) % m).collect();
            let c = berlekamp_massey(&a, m);
            let l = c.len() - 1;
            assert_eq!(l, linear_complexity(&a, m), "{a:?}: {c:?}");
            assert_eq!(c[0], 1, "{a:?}: {c:?}");
            assert!(c.iter().all(|&ci| ci < m), "{a:?}: {c:?}");
            for k in l..n {
                let sum: u64 = (0..=l).map(|i| c[i] * a[k - i]).sum();
                assert_eq!(sum % m, 0, "{a:?}: {c:?} at {k}");
            }
        }
    }

    #[test]
    fn a_system_singular_modulo_every_prime_stops_after_the_refusals_allowed() {
        // P = [[1/2, 1/2], [-1/2, 3/2]] (not a kernel): the equations -pi_0 / 2 - pi_1 / 2
        // = 0 and pi_0 + pi_1 = 1 have no solution modulo any prime, so every solve is
        // refused. The bound allows (bits(2) + bits(2) + 4 / 2) / 30 + 33 = 33 refusals
        // (D_0 = D_1 = 2, b = bits(2) + bits(2) = 4): the lift gives up at the 34th
        // instead of trying every prime below 2^31.
        let rows: Vec<Row> = vec![
            vec![(0, r(1, 2)), (1, r(1, 2))],
            vec![(0, r(-1, 2)), (1, r(3, 2))],
        ];
        assert_eq!(LiftBound::of(&rows, &[0, 1], &[0, 1]).max_skipped, 33);
        assert_both_fail_at(
            &rows,
            LiftCost {
                used: 0,
                refused: 34,
                attempts: 0,
            },
        );
    }

    #[test]
    fn rows_that_are_not_a_kernel_fail_at_the_bound_instead_of_searching() {
        // Row 0 sums to 3/4: A pi = e has a solution, but it is not stationary (the
        // dropped equation fails), so no modulus verifies. Past Hadamard's bound the
        // lift stops with an error naming the class, after a few primes (the old search
        // took up to 2^14 of them).
        let rows: Vec<Row> = vec![
            vec![(0, r(1, 2)), (1, r(1, 4))],
            vec![(0, r(1, 3)), (1, r(2, 3))],
        ];
        for e in [
            stationary(&rows, &[0, 1]),
            stationary_sparse(&rows, &[0, 1]),
        ] {
            let e = e.unwrap_err().to_string();
            assert!(
                e.contains("class of 2 states") && e.contains("not a stochastic"),
                "{e}"
            );
            let used: u64 = e
                .split(" primes used")
                .next()
                .unwrap()
                .rsplit('(')
                .next()
                .unwrap()
                .parse()
                .unwrap();
            assert!(used <= 3, "{e}");
        }
        // A class that is not closed (state 1 also goes to state 2) is refused by name.
        let rows: Vec<Row> = vec![
            vec![(0, r(1, 2)), (1, r(1, 2))],
            vec![(0, r(1, 3)), (2, r(2, 3))],
            vec![(2, r(1, 1))],
        ];
        let e = stationary(&rows, &[0, 1]).unwrap_err().to_string();
        assert!(e.contains("state 1 leaves the class"), "{e}");
    }

    #[test]
    fn rational_reconstruction_recovers_every_fraction_within_its_bound() {
        // M = p1 p2, the first two primes of `primes`, and bound = isqrt(M / 2): every
        // n / d with |n|, d <= bound, gcd(d, M) = 1, comes back from n d^-1 mod M
        // (Wang's theorem: von zur Gathen and Gerhard, Modern Computer Algebra, Thm
        // 5.26), at both ends of the bound too; the residue of 1 / (bound + 1) has no
        // fraction within the bound (|r (bound + 1) - t| < M forces r = 0), so none.
        let mut ps = primes();
        let m = Integer::from(ps.next().unwrap()) * ps.next().unwrap();
        let bound = Integer::from(&m / 2u32).sqrt();
        let residue = |n: &Integer, d: &Integer| -> Integer {
            let inv = Integer::from(d.invert_ref(&m).unwrap());
            (n * inv).modulo(&m)
        };
        let b = bound.clone();
        let b1 = Integer::from(&bound - 1u32);
        let cases: Vec<(Integer, Integer)> = vec![
            (1.into(), 1.into()),
            ((-1).into(), 1.into()),
            (2.into(), 3.into()),
            ((-5).into(), 7.into()),
            (b.clone(), 1.into()),
            (Integer::from(-&b), 1.into()),
            (1.into(), b.clone()),
            (b1.clone(), b.clone()),
            (Integer::from(-&b1), b.clone()),
        ];
        for (n, d) in cases {
            let want = Rational::from((n.clone(), d.clone()));
            assert_eq!(reconstruct(&residue(&n, &d), &m), Some(want), "{n} / {d}");
        }
        let past = Integer::from(&bound + 1u32);
        assert_eq!(reconstruct(&residue(&Integer::from(1), &past), &m), None);
    }

    #[test]
    fn the_prime_test_agrees_with_a_sieve_and_with_gmp() {
        // Miller-Rabin with bases 2, 7, 61 is exact below 4 759 123 141 (Jaeschke, Math.
        // Comp. 61 (1993) 915). Against the sieve of Eratosthenes below 2^16 (downward,
        // so 2 is met before 0 and 1), which holds the strong pseudoprimes to base 2
        // (2047, 3277, 4033, 4681, 8321) and the Carmichael numbers 561, 1105, 1729; and
        // against GMP's test next to 2^20 and below 2^31, where `primes` starts.
        const N: usize = 1 << 16;
        let mut sieve = vec![true; N];
        sieve[0] = false;
        sieve[1] = false;
        for i in 2..N {
            if sieve[i] {
                for j in (i * i..N).step_by(i) {
                    sieve[j] = false;
                }
            }
        }
        for n in (0..N).rev() {
            assert_eq!(is_prime_u32(n as u64), sieve[n], "{n}");
        }
        let near = |a: u64, b: u64| (a..b).map(|n| (n, Integer::from(n).is_probably_prime(40)));
        for (n, gmp) in
            near((1 << 20) - 500, (1 << 20) + 500).chain(near((1 << 31) - 1000, 1 << 31))
        {
            assert_eq!(is_prime_u32(n), gmp != rug::integer::IsPrime::No, "{n}");
        }
        assert!(is_prime_u32((1 << 31) - 1) && !is_prime_u32(46_337 * 46_337));
        // The Carmichael numbers 19 199 271 = 1024651 and 43 127 211 = 1152271 (no
        // factor up to 13) pass a Fermat test to every coprime base, 2, 7 and 61 among them:
        // only the square-root steps of Miller-Rabin find them composite.
        for (n, factors) in [
            (1_024_651u64, [19u64, 199, 271]),
            (1_152_271, [43, 127, 211]),
        ] {
            assert_eq!(factors.iter().product::<u64>(), n);
            assert!([2u64, 7, 61].iter().all(|&a| pow_mod(a, n - 1, n) == 1));
            assert!(!is_prime_u32(n), "{n}");
        }
        // 151 751 28351 = 3215031751, a strong pseudoprime to the bases 2, 3, 5 and 7
        // (Jaeschke's table): only the base 61 exposes it.
        assert_eq!(151u64 * 751 * 28_351, 3_215_031_751);
        assert!(!is_prime_u32(3_215_031_751));
    }

    #[test]
    fn a_reducible_chain_is_an_error() {
        let rows = vec![vec![(0, 1.0, 1.0)], vec![(1, 0.0, 1.0)]];
        assert!(additive_functional(&rows, &[0.5, 0.5], 3).is_err());
        assert!(additive_functional(&rows, &[0.5, 0.5], 0).is_err());
    }
}
