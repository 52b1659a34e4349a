//! Test vectors for the float RTL, written from the bit-exact model ([`raybeat_fpga::float`]).
//!
//! One file per operation under `<dir>/float_f<frac>/<op>.hex`; each line holds five 32-bit
//! hex words `a b r0 r1 r2` (see `rtl/tb/tb_float.sv`). Each file starts with edge cases
//! (zeros of both signs, non-canonical zeros, exponent limits, equal magnitudes of opposite
//! sign, huge exponent ratios) and is filled up with seeded random values, half of them
//! with nearby exponents so cancellation and alignment paths are hit.

use raybeat_fpga::float::Fmt;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Operations written, in file order.
pub const OPS: [&str; 9] = ["add", "mul", "cmp", "pow2", "from_int", "to_int", "rsqrt", "wrap", "absneg"];

fn edge_values(f: Fmt) -> Vec<u32> {
    let w = f.width();
    let sign = 1u32 << (w - 1);
    let fm = (1u32 << f.frac) - 1;
    let e = |e: u32, fr: u32| (e << f.frac) | (fr & fm);
    let mut v = vec![
        0,
        sign,                // -0
        e(0, 5),             // non-canonical zero
        e(1, 0),             // smallest normal
        e(1, fm),
        e(127, 0),           // 1.0
        e(127, fm),          // just below 2
        e(126, fm),          // just below 1
        e(128, 0),           // 2.0
        e(254, fm),
        e(255, 0),
        e(255, fm),          // largest magnitude
        e(127 + 24, 1),      // huge ratio against 1.0
        e(127 - 24, 3),
        e(133, 1 << (f.frac - 1)),
    ];
    let pos = v.clone();
    v.extend(pos.iter().map(|x| x | sign));
    v
}

fn random_value(rng: &mut ChaCha8Rng, f: Fmt) -> u32 {
    rng.random::<u32>() & (((1u64 << f.width()) - 1) as u32)
}

/// A pair with exponents at most 3 apart: exercises cancellation and the alignment shifter.
fn near_pair(rng: &mut ChaCha8Rng, f: Fmt) -> (u32, u32) {
    let a = random_value(rng, f);
    let ea = ((a >> f.frac) & 0xff) as i32;
    let eb = (ea + rng.random_range(-3..=3)).clamp(0, 255) as u32;
    let b = (random_value(rng, f) & !(0xff << f.frac)) | (eb << f.frac);
    (a, b)
}

/// Operand pairs: every edge value against every edge value, then random ones up to `n`.
fn pairs(f: Fmt, n: usize, rng: &mut ChaCha8Rng) -> Vec<(u32, u32)> {
    let edges = edge_values(f);
    let mut out: Vec<(u32, u32)> = Vec::with_capacity(n);
    'outer: for &a in &edges {
        for &b in &edges {
            if out.len() >= n / 2 {
                break 'outer;
            }
            out.push((a, b));
        }
    }
    while out.len() < n {
        if out.len().is_multiple_of(2) {
            out.push(near_pair(rng, f));
        } else {
            out.push((random_value(rng, f), random_value(rng, f)));
        }
    }
    out
}

fn line(s: &mut String, w: [u32; 5]) {
    let _ = writeln!(s, "{:08x}{:08x}{:08x}{:08x}{:08x}", w[0], w[1], w[2], w[3], w[4]);
}

/// The text of every vector file for format `f`, `n` vectors each, as (op, contents).
pub fn float_vectors(f: Fmt, n: usize, seed: u64) -> Vec<(&'static str, String)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let pr = pairs(f, n, &mut rng);
    let mut files = Vec::new();
    let mut add = String::new();
    let mut mul = String::new();
    let mut cmp = String::new();
    let mut absneg = String::new();
    for &(a, b) in &pr {
        line(&mut add, [a, b, f.add(a, b), f.sub(a, b), 0]);
        line(&mut mul, [a, b, f.mul(a, b), 0, 0]);
        line(&mut cmp, [a, b, f.min(a, b), f.max(a, b), u32::from(f.lt(a, b))]);
        line(&mut absneg, [a, 0, f.abs(a), f.neg(a), 0]);
    }
    let mut pow2 = String::new();
    let mut rsqrt = String::new();
    let mut wrap = String::new();
    let mut to_int = String::new();
    for (i, &(a, _)) in pr.iter().enumerate() {
        let n8 = (rng.random::<u8>()) as i8;
        let n8 = if i % 3 == 0 { n8 / 16 } else { n8 };
        line(&mut pow2, [a, u32::from(n8 as u8), f.mul_pow2(a, i32::from(n8)), 0, 0]);
        rsqrt_line(&mut rsqrt, f, a);
        // wrap: mostly values of a plausible scene size so the wrapped bits matter
        let k = rng.random_range(0..16u32);
        let x = if i % 2 == 0 { f.from_f64(rng.random_range(-5000.0..5000.0)) } else { a };
        line(&mut wrap, [x, k, f.wrap_pow2(x, k), 0, 0]);
        let y = if i % 2 == 0 { f.from_f64(rng.random_range(-40000.0..40000.0)) } else { a };
        line(&mut to_int, [y, 0, f.to_int(y, 16) as u16 as u32 | if f.to_int(y, 16) < 0 { 0xffff_0000 } else { 0 }, 0, 0]);
    }
    let mut from_int = String::new();
    for i in 0..pr.len() {
        let v: i16 = match i {
            0 => 0,
            1 => i16::MIN,
            2 => i16::MAX,
            3 => -1,
            4 => 1,
            _ => rng.random(),
        };
        line(&mut from_int, [u32::from(v as u16), 0, f.from_int(i64::from(v)), 0, 0]);
    }
    files.push(("add", add));
    files.push(("mul", mul));
    files.push(("cmp", cmp));
    files.push(("pow2", pow2));
    files.push(("from_int", from_int));
    files.push(("to_int", to_int));
    files.push(("rsqrt", rsqrt));
    files.push(("wrap", wrap));
    files.push(("absneg", absneg));
    files
}

fn rsqrt_line(s: &mut String, f: Fmt, a: u32) {
    line(s, [a, 0, f.rsqrt(a), 0, 0]);
}

/// Folder of the vectors of format `f` under `dir`.
pub fn float_dir(dir: &Path, f: Fmt) -> PathBuf {
    dir.join(format!("float_f{}", f.frac))
}

/// Write the vector files of `f` under `dir` (created as needed).
pub fn write_float_vectors(dir: &Path, f: Fmt, n: usize, seed: u64) -> raybeat_core::Result<PathBuf> {
    let out = float_dir(dir, f);
    std::fs::create_dir_all(&out).map_err(|e| raybeat_core::Error::user_file(&out, e))?;
    for (op, text) in float_vectors(f, n, seed) {
        let p = out.join(format!("{op}.hex"));
        std::fs::write(&p, text).map_err(|e| raybeat_core::Error::user_file(&p, e))?;
    }
    Ok(out)
}

/// Vector counts per width committed under `tests/vectors` (kept small for the repository).
pub const COMMITTED: [(u32, usize); 4] = [(18, 3000), (10, 600), (14, 600), (23, 600)];
/// Seed of the committed vectors.
pub const SEED: u64 = 0x5eed_f1a7;

/// One many-pixel frame case for `make -C rtl test-gpu`.
pub struct GpuCase {
    pub name: String,
    pub scene: raybeat_fpga::sdf::FpgaScene,
    pub cores: u32,
    pub regs: raybeat_fpga::registers::Registers,
}

/// Small frames of every scene (about 1200 different pixels each) with cameras that hit the
/// shapes, plus cases that change the number of cores, cap the iterations and shade by steps.
pub fn gpu_cases() -> Vec<GpuCase> {
    use raybeat_fpga::registers::{look_at, Registers};
    use raybeat_fpga::sdf::FpgaScene;
    let (w, h) = (40, 30);
    let cam = |scene: FpgaScene, eye: [f32; 3]| {
        let mut r = Registers::source_camera(scene, w, h);
        r.eye = eye;
        r.look_at = look_at(eye, [0.0; 3], [0.0, 1.0, 0.0]).expect("valid test camera");
        r.zplane = 24.0;
        r
    };
    let mut cases = Vec::new();
    for scene in FpgaScene::ALL {
        let eye = match scene {
            FpgaScene::Box | FpgaScene::Crosses => [-3.0, -4.0, -5.0],
            FpgaScene::BoxMinusSphere => [2.5, 2.0, 3.0],
            FpgaScene::Shapes => [3.0, 2.0, -4.0],
            FpgaScene::Menger => [-1.8, 1.3, 2.4],
            FpgaScene::Sierpinski => [1.6, 1.2, 2.6],
        };
        cases.push(GpuCase { name: format!("{}_c4", scene.name()), scene, cores: 4, regs: cam(scene, eye) });
    }
    // the ring with another core count, a low iteration cap, fog and iteration shading
    let mut r = cam(FpgaScene::Box, [-2.0, 1.5, -2.5]);
    r.iter_cap = 5;
    r.shade = 9;
    r.shifts = [3, 4, 6, 1];
    r.enables = [true, true, false, true];
    cases.push(GpuCase { name: "box_c2_cap_shade".into(), scene: FpgaScene::Box, cores: 2, regs: r });
    cases
}

/// The files of the many-pixel cases, as (file name, contents): `<case>.regs` (register
/// writes, first line `# scene S cores N`), `<case>.px` (the model's per-pixel records) and
/// `<case>.stats` (the model's statistics line).
pub fn gpu_vector_files() -> Vec<(String, String)> {
    use raybeat_fpga::float::FP27;
    use raybeat_fpga::gpu::{records, render_fp, stats_line};
    let mut files = Vec::new();
    for case in gpu_cases() {
        let bits = case.regs.bits(FP27);
        let f = render_fp(case.scene, &bits, case.cores);
        let mut regs = format!("# scene {} cores {}\n", case.scene.name(), case.cores);
        for (a, v) in bits.writes() {
            let _ = writeln!(regs, "w {a:x} {v:x}");
        }
        files.push((format!("{}.regs", case.name), regs));
        files.push((format!("{}.px", case.name), records(&f)));
        files.push((format!("{}.stats", case.name), stats_line(&f) + "\n"));
    }
    files
}

/// Write the many-pixel case files under `<dir>/gpu`.
pub fn write_gpu_vectors(dir: &Path) -> raybeat_core::Result<Vec<PathBuf>> {
    let out = dir.join("gpu");
    std::fs::create_dir_all(&out).map_err(|e| raybeat_core::Error::user_file(&out, e))?;
    let mut written = Vec::new();
    for (name, text) in gpu_vector_files() {
        let p = out.join(name);
        std::fs::write(&p, text).map_err(|e| raybeat_core::Error::user_file(&p, e))?;
        written.push(p);
    }
    Ok(written)
}
