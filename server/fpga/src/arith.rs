//! The arithmetic the marching model is written against, so one copy of the algorithm runs
//! bit-exactly as the RTL ([`Fp`], any fraction width) and in IEEE f32 ([`F32`], the same
//! algorithm the WGSL reference in `shaders/fpga/` runs).

use super::float::Fmt;

pub trait Arith: Copy {
    type T: Copy + PartialEq + std::fmt::Debug;
    fn zero(self) -> Self::T;
    fn from_int(self, v: i64) -> Self::T;
    /// A register value handed over by the host (rounded as the host rounds it).
    fn from_f64(self, v: f64) -> Self::T;
    fn to_f64(self, a: Self::T) -> f64;
    /// `1/n`, the elaboration-time constant of the RTL.
    fn recip_int(self, n: u64) -> Self::T;
    fn add(self, a: Self::T, b: Self::T) -> Self::T;
    fn mul(self, a: Self::T, b: Self::T) -> Self::T;
    fn lt(self, a: Self::T, b: Self::T) -> bool;
    fn neg(self, a: Self::T) -> Self::T;
    fn abs(self, a: Self::T) -> Self::T;
    fn mul_pow2(self, a: Self::T, n: i32) -> Self::T;
    fn rsqrt(self, a: Self::T) -> Self::T;
    fn wrap_pow2(self, a: Self::T, k: u32) -> Self::T;
    /// Truncation toward zero, saturating to `ow` signed bits.
    fn to_int(self, a: Self::T, ow: u32) -> i64;

    fn sub(self, a: Self::T, b: Self::T) -> Self::T {
        self.add(a, self.neg(b))
    }
    /// `fp_cmp.o_min` (b when equal).
    fn min(self, a: Self::T, b: Self::T) -> Self::T {
        if self.lt(a, b) {
            a
        } else {
            b
        }
    }
    /// `fp_cmp.o_max` (a when equal).
    fn max(self, a: Self::T, b: Self::T) -> Self::T {
        if self.lt(a, b) {
            b
        } else {
            a
        }
    }
}

/// The RTL's float, bit for bit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Fp(pub Fmt);

impl Arith for Fp {
    type T = u32;
    fn zero(self) -> u32 {
        0
    }
    fn from_int(self, v: i64) -> u32 {
        self.0.from_int(v)
    }
    fn from_f64(self, v: f64) -> u32 {
        self.0.from_f64(v)
    }
    fn to_f64(self, a: u32) -> f64 {
        self.0.to_f64(a)
    }
    fn recip_int(self, n: u64) -> u32 {
        self.0.recip_int(n)
    }
    fn add(self, a: u32, b: u32) -> u32 {
        self.0.add(a, b)
    }
    fn mul(self, a: u32, b: u32) -> u32 {
        self.0.mul(a, b)
    }
    fn lt(self, a: u32, b: u32) -> bool {
        self.0.lt(a, b)
    }
    fn neg(self, a: u32) -> u32 {
        self.0.neg(a)
    }
    fn abs(self, a: u32) -> u32 {
        self.0.abs(a)
    }
    fn mul_pow2(self, a: u32, n: i32) -> u32 {
        self.0.mul_pow2(a, n)
    }
    fn rsqrt(self, a: u32) -> u32 {
        self.0.rsqrt(a)
    }
    fn wrap_pow2(self, a: u32, k: u32) -> u32 {
        self.0.wrap_pow2(a, k)
    }
    fn to_int(self, a: u32, ow: u32) -> i64 {
        self.0.to_int(a, ow)
    }
}

/// IEEE single precision with the same conventions where they matter: rsqrt(0) is the
/// largest finite value (not Inf, so 0 * rsqrt(0) = 0 as in the RTL), conversions truncate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct F32;

impl Arith for F32 {
    type T = f32;
    fn zero(self) -> f32 {
        0.0
    }
    fn from_int(self, v: i64) -> f32 {
        v as f32
    }
    fn from_f64(self, v: f64) -> f32 {
        v as f32
    }
    fn to_f64(self, a: f32) -> f64 {
        f64::from(a)
    }
    fn recip_int(self, n: u64) -> f32 {
        1.0 / n as f32
    }
    fn add(self, a: f32, b: f32) -> f32 {
        a + b
    }
    fn mul(self, a: f32, b: f32) -> f32 {
        a * b
    }
    fn lt(self, a: f32, b: f32) -> bool {
        a < b
    }
    fn neg(self, a: f32) -> f32 {
        -a
    }
    fn abs(self, a: f32) -> f32 {
        a.abs()
    }
    fn mul_pow2(self, a: f32, n: i32) -> f32 {
        a * 2f32.powi(n)
    }
    fn rsqrt(self, a: f32) -> f32 {
        if a == 0.0 {
            f32::MAX
        } else {
            1.0 / a.abs().sqrt()
        }
    }
    fn wrap_pow2(self, a: f32, k: u32) -> f32 {
        let p = (1u32 << k) as f32;
        a - p * (a / p + 0.5).floor()
    }
    fn to_int(self, a: f32, ow: u32) -> i64 {
        let lim = (1i64 << (ow - 1)) as f64;
        (f64::from(a).trunc()).clamp(-lim, lim - 1.0) as i64
    }
}
