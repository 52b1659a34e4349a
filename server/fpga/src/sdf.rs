//! The SDF blocks of `rtl/sdf/` and the scenes of `rtl/scenes/scene_sdf.v`, operation for
//! operation in the same order (the float arithmetic is not associative, so the order is
//! part of the specification).

use super::arith::Arith;
use raybeat_core::{Error, Result};

pub type V3<T> = [T; 3];

/// Levels of the Menger sponge and the Sierpinski tetrahedron (`rtl/scenes/scene_defs.vh`).
pub const MENGER_LEVELS: u32 = 4;
pub const SIERP_LEVELS: u32 = 6;

/// One FPGA scene: a build-time choice of SDF hardware.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FpgaScene {
    /// Box of half-size p0 at the origin.
    Box,
    /// Infinite crosses of half-width p0 repeated every 2^rep.
    Crosses,
    /// Box of half-size p0 minus a sphere of radius p1.
    BoxMinusSphere,
    /// Box p0 intersected with sphere p1, united with the plane y = -p2.
    Shapes,
    /// Menger sponge of half-size 1.
    Menger,
    /// Sierpinski tetrahedron.
    Sierpinski,
}

impl FpgaScene {
    pub const ALL: [FpgaScene; 6] =
        [FpgaScene::Box, FpgaScene::Crosses, FpgaScene::BoxMinusSphere, FpgaScene::Shapes, FpgaScene::Menger, FpgaScene::Sierpinski];

    /// The name used by `make -C rtl SCENE=...` and the API.
    pub fn name(self) -> &'static str {
        match self {
            FpgaScene::Box => "box",
            FpgaScene::Crosses => "crosses",
            FpgaScene::BoxMinusSphere => "box_minus_sphere",
            FpgaScene::Shapes => "shapes",
            FpgaScene::Menger => "menger",
            FpgaScene::Sierpinski => "sierpinski",
        }
    }

    /// Parse a scene name; the WebGPU catalog's names for the same shapes are accepted too.
    pub fn parse(name: &str) -> Result<FpgaScene> {
        let n = name.trim().to_ascii_lowercase().replace('-', "_");
        let s = match n.as_str() {
            "box" | "cube" => FpgaScene::Box,
            "crosses" | "lattice" | "cross_lattice" => FpgaScene::Crosses,
            "box_minus_sphere" | "cube_minus_sphere" => FpgaScene::BoxMinusSphere,
            "shapes" => FpgaScene::Shapes,
            "menger" => FpgaScene::Menger,
            "sierpinski" => FpgaScene::Sierpinski,
            _ => {
                let names: Vec<&str> = FpgaScene::ALL.iter().map(|s| s.name()).collect();
                return Err(Error::bad_input("scene", format!("unknown FPGA scene '{name}' (one of: {})", names.join(", "))));
            }
        };
        Ok(s)
    }

    /// The WebGPU scene with the same geometry where it stands (its catalog name), if there
    /// is one: its rig's camera then frames this scene too. Box and shapes have none, and
    /// neither has the Menger sponge: the page's Menger is an infinite, repeated sponge that
    /// its camera flies through, the FPGA's one sponge at the origin.
    pub fn gpu_twin(self) -> Option<&'static str> {
        match self {
            FpgaScene::Crosses => Some("lattice"),
            FpgaScene::BoxMinusSphere => Some("cube_minus_sphere"),
            FpgaScene::Sierpinski => Some("sierpinski"),
            FpgaScene::Box | FpgaScene::Shapes | FpgaScene::Menger => None,
        }
    }

    /// Default scene parameters p0..p3 and repetition power (the source's numbers).
    pub fn defaults(self) -> ([f32; 4], u8) {
        match self {
            FpgaScene::Box => ([1.0, 0.0, 0.0, 0.0], 0),
            FpgaScene::Crosses => ([0.5, 0.0, 0.0, 0.0], 3),
            FpgaScene::BoxMinusSphere => ([1.0, 1.3, 0.0, 0.0], 0),
            FpgaScene::Shapes => ([1.0, 1.3, 1.5, 0.0], 0),
            FpgaScene::Menger | FpgaScene::Sierpinski => ([0.0; 4], 0),
        }
    }

    /// The distance at `p`, as `scene_sdf` computes it.
    pub fn sdf<A: Arith>(self, a: A, p: V3<A::T>, par: &[A::T; 4], rep: u32) -> A::T {
        match self {
            FpgaScene::Box => sd_box(a, p, [par[0]; 3]),
            FpgaScene::Crosses => sd_cross(a, repeat(a, p, rep), par[0]),
            FpgaScene::BoxMinusSphere => op_difference(a, sd_box(a, p, [par[0]; 3]), sd_sphere(a, p, par[1])),
            FpgaScene::Shapes => op_union(a, op_intersection(a, sd_box(a, p, [par[0]; 3]), sd_sphere(a, p, par[1])), sd_plane(a, p, par[2])),
            FpgaScene::Menger => sd_menger(a, p, MENGER_LEVELS),
            FpgaScene::Sierpinski => sd_sierpinski(a, p, SIERP_LEVELS),
        }
    }
}

/// `vec_dot`: (ax*bx + ay*by) + az*bz.
pub fn dot<A: Arith>(a: A, u: V3<A::T>, v: V3<A::T>) -> A::T {
    let xy = a.add(a.mul(u[0], v[0]), a.mul(u[1], v[1]));
    a.add(xy, a.mul(u[2], v[2]))
}

/// `vec_length`: (v.v) * rsqrt(v.v).
pub fn length<A: Arith>(a: A, v: V3<A::T>) -> A::T {
    let sq = dot(a, v, v);
    a.mul(sq, a.rsqrt(sq))
}

/// `vec_normalize`: v * rsqrt(v.v).
pub fn normalize<A: Arith>(a: A, v: V3<A::T>) -> V3<A::T> {
    let inv = a.rsqrt(dot(a, v, v));
    [a.mul(v[0], inv), a.mul(v[1], inv), a.mul(v[2], inv)]
}

/// `mat3_mul` with rows.
pub fn mat3_mul<A: Arith>(a: A, m: &[V3<A::T>; 3], v: V3<A::T>) -> V3<A::T> {
    [dot(a, m[0], v), dot(a, m[1], v), dot(a, m[2], v)]
}

/// `sdf_sphere`.
pub fn sd_sphere<A: Arith>(a: A, p: V3<A::T>, r: A::T) -> A::T {
    a.add(length(a, p), a.neg(r))
}

/// `sdf_box`.
pub fn sd_box<A: Arith>(a: A, p: V3<A::T>, b: V3<A::T>) -> A::T {
    let q = [0, 1, 2].map(|i| a.add(a.abs(p[i]), a.neg(b[i])));
    let mq = q.map(|c| a.max(c, a.zero()));
    let m_yz = a.max(q[1], q[2]);
    let m_xyz = a.max(q[0], m_yz);
    let inner = a.min(m_xyz, a.zero());
    a.add(length(a, mq), inner)
}

/// `sdf_plane`: y + h.
pub fn sd_plane<A: Arith>(a: A, p: V3<A::T>, h: A::T) -> A::T {
    a.add(p[1], h)
}

/// `cross_dist`.
pub fn cross_dist<A: Arith>(a: A, p: V3<A::T>) -> A::T {
    let [ax, ay, az] = p.map(|c| a.abs(c));
    let mxy = a.max(ax, ay);
    let myz = a.max(ay, az);
    let mzx = a.max(az, ax);
    a.min(a.min(mxy, myz), mzx)
}

/// `sdf_cross`.
pub fn sd_cross<A: Arith>(a: A, p: V3<A::T>, r: A::T) -> A::T {
    a.add(cross_dist(a, p), a.neg(r))
}

/// `sdf_repeat`.
pub fn repeat<A: Arith>(a: A, p: V3<A::T>, k: u32) -> V3<A::T> {
    p.map(|c| a.wrap_pow2(c, k))
}

pub fn op_union<A: Arith>(a: A, x: A::T, y: A::T) -> A::T {
    a.min(x, y)
}
pub fn op_intersection<A: Arith>(a: A, x: A::T, y: A::T) -> A::T {
    a.max(x, y)
}
pub fn op_difference<A: Arith>(a: A, x: A::T, y: A::T) -> A::T {
    a.max(x, a.neg(y))
}

/// `sdf_menger`: max(box(p, 1), hole_0 .. hole_{levels-1}).
pub fn sd_menger<A: Arith>(a: A, p: V3<A::T>, levels: u32) -> A::T {
    let one = a.from_int(1);
    let mut d = sd_box(a, p, [one; 3]);
    let third = a.recip_int(3);
    for level in 0..levels {
        let s = 3u64.pow(level);
        let scale = a.from_int(s as i64);
        let q = p.map(|c| a.wrap_pow2(a.mul(c, scale), 1));
        let t = a.add(third, a.neg(cross_dist(a, q)));
        d = a.max(d, a.mul(t, a.recip_int(s)));
    }
    d
}

fn fold<A: Arith>(a: A, x: A::T, y: A::T) -> (A::T, A::T) {
    let s = a.add(x, y);
    if a.lt(s, a.zero()) {
        (a.neg(y), a.neg(x))
    } else {
        (x, y)
    }
}

/// `sdf_sierpinski`.
pub fn sd_sierpinski<A: Arith>(a: A, p: V3<A::T>, levels: u32) -> A::T {
    let neg_one = a.neg(a.from_int(1));
    let [mut x, mut y, mut z] = p;
    for _ in 0..levels {
        (x, y) = fold(a, x, y);
        (x, z) = fold(a, x, z);
        (y, z) = fold(a, y, z);
        x = a.add(a.mul_pow2(x, 1), neg_one);
        y = a.add(a.mul_pow2(y, 1), neg_one);
        z = a.add(a.mul_pow2(z, 1), neg_one);
    }
    let r = a.add(length(a, [x, y, z]), neg_one);
    a.mul_pow2(r, -(levels as i32))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arith::{Fp, F32};
    use crate::float::FP27;

    #[test]
    fn f32_distances_match_closed_forms() {
        let a = F32;
        assert!((sd_sphere(a, [3.0, 4.0, 0.0], 1.0) - 4.0).abs() < 1e-6);
        assert!((sd_box(a, [2.0, 0.0, 0.0], [1.0; 3]) - 1.0).abs() < 1e-6);
        assert!((sd_box(a, [0.5, 0.0, 0.0], [1.0; 3]) + 0.5).abs() < 1e-6);
        assert!((sd_cross(a, repeat(a, [8.0, 8.3, 3.0], 3), 0.5) + 0.2).abs() < 1e-5);
        // the Menger sponge's centre is a hole: positive distance at the origin
        assert!(sd_menger(a, [0.0; 3], 3) > 0.0);
        // (0.95, 0.95, 0.95) stays in the corner cube at every level: solid. (0.9, 0.9, 0.9) is
        // the centre of a level-3 sub-cube (local coordinate 0.1 at that level): carved out.
        assert!(sd_menger(a, [0.95, 0.95, 0.95], 3) < 0.0);
        assert!(sd_menger(a, [0.9, 0.9, 0.9], 3) > 0.0);
    }

    #[test]
    fn fp27_distances_track_f32_within_format_error() {
        let fp = Fp(FP27);
        let pts = [[1.5f64, -2.0, 0.3], [-0.2, 0.95, 0.1], [4.0, 9.0, -13.0], [0.7, 0.7, 0.7]];
        for s in FpgaScene::ALL {
            let (par, rep) = s.defaults();
            for p in pts {
                let want = s.sdf(F32, p.map(|c| c as f32), &par, u32::from(rep));
                let pb = p.map(|c| fp.from_f64(c));
                let parb = par.map(|c| fp.from_f64(f64::from(c)));
                let got = fp.to_f64(s.sdf(fp, pb, &parb, u32::from(rep)));
                assert!((got - f64::from(want)).abs() < 2e-3 * (1.0 + f64::from(want.abs())), "{} at {p:?}: {got} vs {want}", s.name());
            }
        }
    }

    #[test]
    fn unknown_scene_is_bad_input() {
        assert!(FpgaScene::parse("teapot").unwrap_err().is_bad_input());
        assert_eq!(FpgaScene::parse("Cube-Minus-Sphere").unwrap(), FpgaScene::BoxMinusSphere);
    }
}
