//! A natural logarithm for the onset detector's log spectrum (`ln(1 + gain |X|)` on every
//! voting bin of every onset hop, ~370 values): libm's `logf` is a call per value and was
//! the largest single item of the analysis profile. This one is branch-free arithmetic on
//! the float's bits, so a loop over a slice of it vectorises.
//!
//! Method: `x = 2^e * m` with `m` in [sqrt(1/2), sqrt(2)), then
//! `ln m = 2 atanh(s) = 2 (s + s^3/3 + ... + s^9/9)` with `s = (m - 1) / (m + 1)`,
//! |s| <= 0.1716, so the first omitted term is below 7e-10; the rest of the error is f32
//! rounding. Measured against f64 `ln` on every 13th float in [1, 2^24) (15.5 million
//! values, the same arithmetic in numpy float32): at most 1.94 ulp of the result, absolute
//! error at most 1.0e-6 (about half an ulp of ln x near 16.6); the unit test below checks
//! 2 ulp and 1.2e-6 on every 97th float.
//!
//! Valid for positive, normal, finite `x` (the detector's argument is always >= 1); other
//! inputs give a finite but meaningless value.

const SQRT_HALF_BITS: i32 = 0x3f35_04f3;
/// ln 2 split into 355/512 (9 significant bits, so `e * LN2_HI` is exact for every exponent)
/// and the rest.
const LN2_HI: f32 = 0.693_359_375;
const LN2_LO: f32 = -2.121_944_4e-4;

/// Natural logarithm of a positive normal `x` (see the module doc for the error bound).
#[inline]
pub fn ln(x: f32) -> f32 {
    let bits = x.to_bits() as i32;
    // exponent that puts the mantissa in [sqrt(1/2), sqrt(2))
    let e = bits.wrapping_sub(SQRT_HALF_BITS) >> 23;
    let m = f32::from_bits(bits.wrapping_sub(e << 23) as u32);
    let s = (m - 1.0) / (m + 1.0);
    let s2 = s * s;
    let p = s2 * (1.0 / 3.0 + s2 * (1.0 / 5.0 + s2 * (1.0 / 7.0 + s2 * (1.0 / 9.0))));
    let ef = e as f32;
    ef * LN2_HI + (2.0 * s + (2.0 * s * p + ef * LN2_LO))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ulp(x: f32) -> f64 {
        let a = x.abs();
        (f32::from_bits(a.to_bits() + 1) - a) as f64
    }

    #[test]
    fn ln_is_within_2_ulp_and_1_2e_6_of_f64_ln_on_1_to_2_pow_24() {
        let (mut worst_ulp, mut worst_abs) = (0.0f64, 0.0f64);
        let (lo, hi) = (1.0f32.to_bits(), 16_777_216.0f32.to_bits());
        for b in (lo..hi).step_by(97) {
            let x = f32::from_bits(b);
            let want = (x as f64).ln();
            let err = (ln(x) as f64 - want).abs();
            worst_abs = worst_abs.max(err);
            // at x = 1 the result is 0: measure in ulp of the true value, at least of 1e-7
            worst_ulp = worst_ulp.max(err / ulp((want as f32).max(1e-7)));
        }
        assert!(worst_ulp <= 2.0, "worst {worst_ulp} ulp");
        assert!(worst_abs < 1.2e-6, "worst absolute error {worst_abs}");
    }

    #[test]
    fn ln_of_small_positive_values_keeps_relative_error_below_3e_7() {
        for i in 1..100_000 {
            let x = i as f32 * 1e-5; // (0, 1): negative logs
            let want = (x as f64).ln();
            let rel = ((ln(x) as f64 - want) / want.abs().max(1e-3)).abs();
            assert!(rel < 3e-7, "x {x}: {} vs {want}", ln(x));
        }
    }

    #[test]
    fn powers_of_two_are_exact_multiples_of_ln2() {
        for e in -100..100 {
            let x = 2f32.powi(e);
            assert!((ln(x) as f64 - e as f64 * std::f64::consts::LN_2).abs() < 2e-5, "2^{e}");
        }
    }
}
