//! Bit-exact model of the RTL float (`rtl/float/`): 1 sign bit, 8 exponent bits (bias 127)
//! and `frac` fraction bits (18 in the 1.8.18 format), stored in the low bits of a `u32`.
//!
//! Conventions, identical to the Verilog: no denormals, Inf or NaN; an exponent field of 0
//! is zero whatever the fraction; results that are zero or underflow are `+0`; results that
//! overflow saturate to the largest magnitude; add, multiply and conversions truncate
//! (round toward zero), as the source design did. Every function here mirrors one Verilog
//! module step for step, and `tests/vectors/` holds vectors both are checked against.

/// A float format `1.8.frac`, `frac` in 4..=23.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Fmt {
    pub frac: u32,
}

/// The source design's format, 1.8.18 (27 bits).
pub const FP27: Fmt = Fmt { frac: 18 };

const GUARD: u32 = 3;

impl Fmt {
    pub const fn new(frac: u32) -> Fmt {
        Fmt { frac }
    }
    /// Total width in bits.
    pub const fn width(self) -> u32 {
        9 + self.frac
    }
    fn frac_mask(self) -> u32 {
        (1 << self.frac) - 1
    }
    fn mag_mask(self) -> u32 {
        (1 << (self.width() - 1)) - 1
    }
    fn sign(self, x: u32) -> u32 {
        (x >> (self.width() - 1)) & 1
    }
    fn exp(self, x: u32) -> u32 {
        (x >> self.frac) & 0xff
    }
    fn pack(self, sign: u32, exp: u32, frac: u32) -> u32 {
        (sign << (self.width() - 1)) | (exp << self.frac) | (frac & self.frac_mask())
    }
    fn saturate(self, sign: u32) -> u32 {
        self.pack(sign, 0xff, self.frac_mask())
    }
    /// True for any encoding with exponent 0.
    pub fn is_zero(self, x: u32) -> bool {
        self.exp(x) == 0
    }

    /// Nearest-below conversion from f64 (truncation, as the hardware rounds), flushing
    /// tiny values to zero and saturating huge ones. Non-finite input maps to 0 (NaN) or
    /// saturation (Inf); callers validate user values before they get here.
    pub fn from_f64(self, v: f64) -> u32 {
        if v.is_nan() || v == 0.0 {
            return 0;
        }
        let sign = u32::from(v < 0.0);
        let a = v.abs();
        if a.is_infinite() {
            return self.saturate(sign);
        }
        let bits = a.to_bits();
        let e = ((bits >> 52) & 0x7ff) as i64 - 1023 + 127;
        if e <= 0 {
            return 0;
        }
        if e > 255 {
            return self.saturate(sign);
        }
        let frac = ((bits >> (52 - self.frac)) & u64::from(self.frac_mask())) as u32;
        self.pack(sign, e as u32, frac)
    }

    /// Exact value of an encoding.
    pub fn to_f64(self, x: u32) -> f64 {
        let e = self.exp(x);
        if e == 0 {
            return 0.0;
        }
        let m = 1.0 + f64::from(x & self.frac_mask()) / f64::from(1u32 << self.frac);
        let v = m * 2f64.powi(e as i32 - 127);
        if self.sign(x) == 1 {
            -v
        } else {
            v
        }
    }

    pub fn neg(self, x: u32) -> u32 {
        x ^ (1 << (self.width() - 1))
    }
    pub fn abs(self, x: u32) -> u32 {
        x & self.mag_mask()
    }

    /// `fp_add`.
    pub fn add(self, a: u32, b: u32) -> u32 {
        let f = self.frac;
        let sw = f + 2 + GUARD;
        let swap = (b & self.mag_mask()) > (a & self.mag_mask());
        let (big, sml) = if swap { (b, a) } else { (a, b) };
        let (eb, es) = (self.exp(big), self.exp(sml));
        let mant = |x: u32, e: u32| -> u64 {
            if e == 0 {
                0
            } else {
                (u64::from((1 << f) | (x & self.frac_mask()))) << GUARD
            }
        };
        let mb = mant(big, eb);
        let ms0 = mant(sml, es);
        let d = eb - es;
        let ms = if d >= sw { 0 } else { ms0 >> d };
        let sum = if self.sign(big) == self.sign(sml) { mb + ms } else { mb - ms };
        if sum == 0 {
            return 0;
        }
        let lead = 63 - sum.leading_zeros();
        let e = eb as i64 + lead as i64 - i64::from(f + GUARD);
        if e <= 0 {
            return 0;
        }
        if e > 255 {
            return self.saturate(self.sign(big));
        }
        let norm = sum << (sw - 1 - lead);
        let frac = ((norm >> (sw - 1 - f)) as u32) & self.frac_mask();
        self.pack(self.sign(big), e as u32, frac)
    }

    /// `a - b` (`fp_add` with `b`'s sign flipped).
    pub fn sub(self, a: u32, b: u32) -> u32 {
        self.add(a, self.neg(b))
    }

    /// `fp_mul`.
    pub fn mul(self, a: u32, b: u32) -> u32 {
        let f = self.frac;
        let (ea, eb) = (self.exp(a), self.exp(b));
        let sign = self.sign(a) ^ self.sign(b);
        let ma = u64::from((1 << f) | (a & self.frac_mask()));
        let mb = u64::from((1 << f) | (b & self.frac_mask()));
        let p = ma * mb;
        let top = ((p >> (2 * f + 1)) & 1) as i64;
        let e = ea as i64 + eb as i64 - 127 + top;
        if ea == 0 || eb == 0 || e <= 0 {
            return 0;
        }
        if e > 255 {
            return self.saturate(sign);
        }
        let frac = if top == 1 { (p >> (f + 1)) as u32 } else { (p >> f) as u32 };
        self.pack(sign, e as u32, frac)
    }

    fn key(self, x: u32) -> i64 {
        if self.exp(x) == 0 {
            0
        } else if self.sign(x) == 1 {
            -i64::from(x & self.mag_mask())
        } else {
            i64::from(x & self.mag_mask())
        }
    }
    /// `fp_cmp.o_lt`.
    pub fn lt(self, a: u32, b: u32) -> bool {
        self.key(a) < self.key(b)
    }
    /// `fp_cmp.o_min` (b when equal).
    pub fn min(self, a: u32, b: u32) -> u32 {
        if self.lt(a, b) {
            a
        } else {
            b
        }
    }
    /// `fp_cmp.o_max` (a when equal).
    pub fn max(self, a: u32, b: u32) -> u32 {
        if self.lt(a, b) {
            b
        } else {
            a
        }
    }

    /// `fp_mul_pow2`: a * 2^n.
    pub fn mul_pow2(self, a: u32, n: i32) -> u32 {
        let ea = self.exp(a);
        let e = ea as i32 + n;
        if ea == 0 || e <= 0 {
            0
        } else if e > 255 {
            self.saturate(self.sign(a))
        } else {
            self.pack(self.sign(a), e as u32, a & self.frac_mask())
        }
    }

    /// `fp_from_int` (any i64 that fits the RTL's integer width).
    pub fn from_int(self, v: i64) -> u32 {
        if v == 0 {
            return 0;
        }
        let sign = u32::from(v < 0);
        let mag = v.unsigned_abs();
        let lead = 63 - mag.leading_zeros();
        let frac = if lead >= self.frac {
            (mag >> (lead - self.frac)) as u32
        } else {
            (mag << (self.frac - lead)) as u32
        };
        self.pack(sign, 127 + lead, frac)
    }

    /// `fp_to_int #(OW)`: truncation toward zero, saturating to `ow` signed bits.
    pub fn to_int(self, a: u32, ow: u32) -> i64 {
        let ea = self.exp(a);
        let k = ea as i64 - 127;
        if ea == 0 || k < 0 {
            return 0;
        }
        let neg = self.sign(a) == 1;
        if k >= i64::from(ow) - 1 {
            return if neg { -(1i64 << (ow - 1)) } else { (1i64 << (ow - 1)) - 1 };
        }
        let mant = u64::from((1 << self.frac) | (a & self.frac_mask()));
        let mag = if k >= i64::from(self.frac) {
            mant << (k - i64::from(self.frac))
        } else {
            mant >> (i64::from(self.frac) - k)
        };
        if neg {
            -(mag as i64)
        } else {
            mag as i64
        }
    }

    /// `fp_const_recip` in `rtl/float/fp_const.vh`: 1/n truncated, for n >= 1.
    pub fn recip_int(self, n: u64) -> u32 {
        let k = 63 - n.leading_zeros();
        let q = (1u64 << (self.frac + k + 1)) / n;
        if (q >> (self.frac + 1)) & 1 == 1 {
            self.pack(0, 127 - k, 0)
        } else {
            self.pack(0, 127 - k - 1, q as u32)
        }
    }

    /// `fp_rsqrt`: magic-constant guess and one Newton step on |a|.
    pub fn rsqrt(self, a: u32) -> u32 {
        let magic = (0x5f37_59df_u32 >> (23 - self.frac)) & self.mag_mask();
        let mag = a & self.mag_mask();
        let y0 = magic.wrapping_sub(mag >> 1) & self.mag_mask();
        let half = self.mul_pow2(mag, -1);
        let y0sq = self.mul(y0, y0);
        let t = self.mul(half, y0sq);
        let u = self.sub(self.three_halves(), t);
        self.mul(y0, u)
    }
    fn three_halves(self) -> u32 {
        self.pack(0, 127, 1 << (self.frac - 1))
    }

    /// `fp_wrap_pow2`: a - 2^k round(a / 2^k) in [-2^(k-1), 2^(k-1)), via fixed point with
    /// frac+4 fractional bits.
    pub fn wrap_pow2(self, a: u32, k: u32) -> u32 {
        let f = self.frac;
        let fb = f + 4;
        let xw = 16 + fb;
        let xmask: u64 = (1u64 << xw) - 1;
        let ea = self.exp(a);
        let mant = u64::from((1 << f) | (a & self.frac_mask()));
        let sh = ea as i64 - 127 + 4;
        let fixed_mag = if ea == 0 {
            0
        } else if sh >= 0 {
            if sh >= i64::from(xw) {
                0
            } else {
                (mant << sh) & xmask
            }
        } else if -sh > i64::from(f + 1) {
            0
        } else {
            mant >> (-sh)
        };
        let fixed = if self.sign(a) == 1 { fixed_mag.wrapping_neg() & xmask } else { fixed_mag };
        let top = fb + k - 1;
        let low_mask = xmask >> (xw - 1 - top);
        let neg = (fixed >> top) & 1 == 1;
        let wrapped = if neg { (fixed | !low_mask) & xmask } else { fixed & low_mask };
        let wmag = if neg { wrapped.wrapping_neg() & xmask } else { wrapped };
        if wmag == 0 {
            return 0;
        }
        let lead = 63 - wmag.leading_zeros();
        let norm = (wmag << (xw - 1 - lead)) & xmask;
        let frac = ((norm >> (xw - 1 - f)) as u32) & self.frac_mask();
        self.pack(u32::from(neg), 127 + lead - fb, frac)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    const F: Fmt = FP27;
    fn v(x: f64) -> u32 {
        F.from_f64(x)
    }
    fn r(x: u32) -> f64 {
        F.to_f64(x)
    }

    #[test]
    fn small_integers_add_and_multiply_exactly() {
        assert_eq!(r(F.add(v(3.0), v(4.0))), 7.0);
        assert_eq!(r(F.sub(v(3.0), v(4.0))), -1.0);
        assert_eq!(r(F.mul(v(-3.0), v(4.0))), -12.0);
        assert_eq!(F.add(v(5.0), v(-5.0)), 0);
    }

    #[test]
    fn results_truncate_toward_zero() {
        // 1 + 2^-20 is below the 18-bit fraction: truncation keeps 1 exactly.
        assert_eq!(r(F.add(v(1.0), v(2f64.powi(-20)))), 1.0);
        // 1 - 2^-20 truncates to the largest value below 1.
        assert_eq!(r(F.sub(v(1.0), v(2f64.powi(-20)))), 1.0 - 2f64.powi(-19));
        let third = r(F.mul(v(1.0 / 3.0), v(3.0)));
        assert!(third < 1.0 && third > 1.0 - 2f64.powi(-17));
    }

    #[test]
    fn overflow_saturates_and_underflow_flushes_to_zero() {
        let big = v(1e38);
        let s = F.mul(big, big);
        assert_eq!(F.exp(s), 255);
        assert_eq!(s & F.frac_mask(), F.frac_mask());
        assert_eq!(F.mul(v(1e-30), v(1e-30)), 0);
        assert_eq!(F.mul_pow2(v(1.0), -127), 0);
    }

    #[test]
    fn rsqrt_is_within_newton_error() {
        for x in [0.01, 0.5, 1.0, 2.0, 3.0, 100.0, 12345.0] {
            let got = r(F.rsqrt(v(x)));
            let want = 1.0 / f64::sqrt(x);
            assert!(((got - want) / want).abs() < 2e-3, "{x}: {got} vs {want}");
        }
    }

    #[test]
    fn wrap_is_centred_modulo_power_of_two() {
        for (x, k, want) in [(5.0, 3, -3.0), (3.0, 3, 3.0), (4.0, 3, -4.0), (-4.5, 3, 3.5), (0.75, 1, 0.75), (1.25, 1, -0.75), (-17.0, 4, -1.0)] {
            assert_eq!(r(F.wrap_pow2(v(x), k)), want, "wrap({x}, 2^{k})");
        }
    }

    #[test]
    fn reciprocal_constants_truncate() {
        assert_eq!(r(F.recip_int(4)), 0.25);
        let third = r(F.recip_int(3));
        assert!(third < 1.0 / 3.0 && 1.0 / 3.0 - third < 2f64.powi(-19));
        assert_eq!(F.recip_int(27), F.from_f64(1.0 / 27.0));
    }

    #[test]
    fn int_conversions_round_trip_and_saturate() {
        for i in [-320i64, -1, 1, 239, 640, 32767] {
            assert_eq!(F.to_int(F.from_int(i), 17), i);
        }
        assert_eq!(F.to_int(v(-2.75), 16), -2);
        assert_eq!(F.to_int(v(1e9), 16), 32767);
        assert_eq!(F.to_int(v(-1e9), 16), -32768);
    }

    #[test]
    fn compare_orders_like_reals_and_treats_signed_zero_as_equal() {
        assert!(F.lt(v(-2.0), v(-1.0)));
        assert!(F.lt(v(-1.0), 0));
        assert!(!F.lt(F.neg(0), 0));
        assert_eq!(r(F.max(v(-3.0), v(2.0))), 2.0);
    }
}
