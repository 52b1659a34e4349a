//! Reductions over slices written as eight independent lanes, so they run as SIMD and are
//! not bound by the latency of one long chain of dependent additions (a sum of 370 values
//! in order costs 370 x 4 cycles however fast the adder is).
//!
//! [`max_from_zero`] gives exactly the value of the sequential fold (a maximum does not
//! depend on the order). [`sum`] and [`sum_squares`] add in a fixed order that differs from
//! left to right, so they differ from the sequential sum by rounding only (a few ulp of the
//! result); the order depends only on the slice, so results are reproducible.

const LANES: usize = 8;

// Not inlined: inlined, its pairing of lanes 0 with 4, 1 with 5, ... led the compiler to lay
// the accumulators out as four two-lane vectors with a shuffle per add (three instructions per
// two values); apart, the loop keeps all eight lanes in one vector register.
#[inline(never)]
fn reduce(acc: [f32; LANES]) -> f32 {
    ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]))
}

/// Sum of `f(x)` over `xs`, lane `j` taking the elements at `j mod 8`, the tail added last.
#[inline]
fn lane_sum(xs: &[f32], f: impl Fn(f32) -> f32) -> f32 {
    let mut acc = [0.0f32; LANES];
    let (chunks, tail) = xs.as_chunks::<LANES>();
    for c in chunks {
        for j in 0..LANES {
            acc[j] += f(c[j]);
        }
    }
    let mut s = reduce(acc);
    for &x in tail {
        s += f(x);
    }
    s
}

/// Sum of the values.
pub fn sum(xs: &[f32]) -> f32 {
    lane_sum(xs, |x| x)
}

/// Sum of the squares of the values.
pub fn sum_squares(xs: &[f32]) -> f32 {
    lane_sum(xs, |x| x * x)
}

/// `xs.iter().fold(0.0, |m, x| m.max(x))` for values that are not NaN: the largest value,
/// or 0 when all are below 0 (or `xs` is empty).
pub fn max_from_zero(xs: &[f32]) -> f32 {
    let mx = |a: f32, b: f32| if b > a { b } else { a };
    let mut acc = [0.0f32; LANES];
    let (chunks, tail) = xs.as_chunks::<LANES>();
    for c in chunks {
        for j in 0..LANES {
            acc[j] = mx(acc[j], c[j]);
        }
    }
    let mut m = acc.iter().fold(0.0f32, |m, &a| mx(m, a));
    for &x in tail {
        m = mx(m, x);
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn lane_sums_match_f64_sums_within_rounding_and_the_max_matches_the_fold_exactly() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for len in [0usize, 1, 7, 8, 9, 63, 370, 743] {
            let xs: Vec<f32> = (0..len).map(|_| rng.random_range(0.0f32..10.0)).collect();
            let exact: f64 = xs.iter().map(|&x| x as f64).sum();
            let exact_sq: f64 = xs.iter().map(|&x| (x as f64) * (x as f64)).sum();
            // n additions in f32: relative error below n * 2^-24
            let tol = |v: f64| v * (len as f64 + 1.0) * 6e-8 + 1e-30;
            assert!((sum(&xs) as f64 - exact).abs() <= tol(exact), "len {len}");
            assert!((sum_squares(&xs) as f64 - exact_sq).abs() <= tol(exact_sq), "len {len}");
            assert_eq!(max_from_zero(&xs), xs.iter().fold(0.0f32, |m, x| m.max(*x)), "len {len}");
        }
        assert_eq!(max_from_zero(&[-3.0, -1.0]), 0.0);
    }
}
