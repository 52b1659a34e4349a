//! Software model of the GPU (`rtl/march/`): the same ray generator, marching step, colour
//! and the re-entrant ring's scheduling, so it predicts every pixel *and* the cycle count of
//! the RTL exactly. Generic over [`Arith`]: bit-exact with [`Fp`], IEEE with [`F32`](super::arith::F32).

use super::arith::{Arith, Fp};
use super::latency;
use super::registers::RegBits;
use super::sdf::{mat3_mul, normalize, FpgaScene, V3};
use std::fmt::Write as _;

/// Final state of a ray (`S_*` in `rtl/march/march_state.vh`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    Active = 0,
    Hit = 1,
    Miss = 2,
    Cap = 3,
}

/// One pixel as it leaves the pipeline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PixelOut<T> {
    pub status: Status,
    pub iter: u32,
    pub depth: T,
    pub rgb: [u8; 3],
}

/// Marching constants, in the arithmetic's own number type.
#[derive(Debug, Clone, Copy)]
pub struct MarchRegs<T> {
    pub eye: V3<T>,
    pub m: [V3<T>; 3],
    pub zplane: T,
    pub eps: T,
    pub max_depth: T,
    pub params: [T; 4],
    pub rep: u32,
    pub cap: u32,
}

/// A pixel in flight.
#[derive(Debug, Clone, Copy)]
struct Ray<T> {
    x: u32,
    y: u32,
    dir: V3<T>,
    pos: V3<T>,
    depth: T,
    iter: u32,
    status: Status,
}

/// `raygen`: direction through pixel (x, y).
pub fn ray_dir<A: Arith>(a: A, r: &MarchRegs<A::T>, w: u32, h: u32, x: u32, y: u32) -> V3<A::T> {
    let cx = a.from_int(i64::from(x) - i64::from(w >> 1));
    let cy = a.from_int(i64::from(h >> 1) - i64::from(y));
    let n = normalize(a, [cx, cy, a.neg(r.zplane)]);
    mat3_mul(a, &r.m, n)
}

/// One `march_core` step.
fn step<A: Arith>(a: A, scene: FpgaScene, r: &MarchRegs<A::T>, ray: &mut Ray<A::T>) {
    if ray.status != Status::Active {
        return;
    }
    let d = scene.sdf(a, ray.pos, &r.params, r.rep);
    if a.lt(d, r.eps) {
        ray.status = Status::Hit;
        return;
    }
    for i in 0..3 {
        ray.pos[i] = a.add(ray.pos[i], a.mul(ray.dir[i], d));
    }
    ray.depth = a.add(ray.depth, d);
    ray.iter += 1;
    ray.status = if !a.lt(ray.depth, r.max_depth) {
        Status::Miss
    } else if ray.iter >= r.cap {
        Status::Cap
    } else {
        Status::Active
    };
}

/// March one pixel to the end (no ring): the reference result for that pixel.
pub fn march_pixel<A: Arith>(a: A, scene: FpgaScene, r: &MarchRegs<A::T>, w: u32, h: u32, x: u32, y: u32) -> (Status, u32, A::T) {
    let mut ray = Ray { x, y, dir: ray_dir(a, r, w, h, x, y), pos: r.eye, depth: a.zero(), iter: 0, status: Status::Active };
    while ray.status == Status::Active {
        step(a, scene, r, &mut ray);
    }
    (ray.status, ray.iter, ray.depth)
}

/// `colour`: depth bands per channel, fog, iteration shading; black unless a hit.
pub fn colour<A: Arith>(a: A, status: Status, iter: u32, depth: A::T, shifts: [i8; 4], en: [bool; 4], shade: u32) -> [u8; 3] {
    if status != Status::Hit {
        return [0; 3];
    }
    let iv: [i64; 4] = [0, 1, 2, 3].map(|c| a.to_int(a.mul_pow2(depth, i32::from(shifts[c])), 16));
    let fog = iv[3].clamp(0, 255) as u32;
    let k = (u64::from(iter) * u64::from(shade)).min(256) as u32;
    [0, 1, 2].map(|c| {
        let mut v = if en[c] { (iv[c] as u8) as u32 } else { 0 };
        if en[3] {
            v = v.saturating_sub(fog);
        }
        ((v * (256 - k)) >> 8) as u8
    })
}

/// A rendered frame with the RTL's statistics.
#[derive(Debug, Clone)]
pub struct ModelFrame<T> {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<PixelOut<T>>,
    pub cycles: u64,
    pub reentries: u64,
    pub iter_sum: u64,
    pub hits: u64,
    pub trip: u32,
}

impl<T: Copy> ModelFrame<T> {
    pub fn rgb(&self) -> Vec<u8> {
        self.pixels.iter().flat_map(|p| p.rgb).collect()
    }
    pub fn mean_iterations(&self) -> f32 {
        self.iter_sum as f32 / self.pixels.len().max(1) as f32
    }
}

/// Render a frame through a model of the ring: `cores` steps per trip, re-entry first,
/// new pixels in raster order into free slots. Counts cycles as `gpu_core` does.
pub fn render<A: Arith>(a: A, scene: FpgaScene, regs: &MarchRegs<A::T>, colour_regs: ([i8; 4], [bool; 4], u32), w: u32, h: u32, cores: u32) -> ModelFrame<A::T> {
    let trip = latency::trip(scene, cores) as usize;
    let total = (w * h) as usize;
    let mut ring: Vec<Option<Ray<A::T>>> = vec![None; trip];
    let mut out: Vec<Option<PixelOut<A::T>>> = vec![None; total];
    let (mut issued, mut finished) = (0usize, 0usize);
    let (mut reentries, mut iter_sum, mut hits) = (0u64, 0u64, 0u64);
    let mut n: u64 = 0;
    let mut last_leave = 0u64;
    let run = |ray: &mut Ray<A::T>| {
        for _ in 0..cores {
            step(a, scene, regs, ray);
        }
    };
    while finished < total {
        let slot = (n % trip as u64) as usize;
        let tail = ring[slot].take();
        let mut next = None;
        match tail {
            Some(mut ray) if ray.status == Status::Active => {
                reentries += 1;
                run(&mut ray);
                next = Some(ray);
            }
            other => {
                if let Some(ray) = other {
                    let rgb = colour(a, ray.status, ray.iter, ray.depth, colour_regs.0, colour_regs.1, colour_regs.2);
                    out[(ray.y * w + ray.x) as usize] = Some(PixelOut { status: ray.status, iter: ray.iter, depth: ray.depth, rgb });
                    iter_sum += u64::from(ray.iter);
                    hits += u64::from(ray.status == Status::Hit);
                    finished += 1;
                    last_leave = n;
                }
                if issued < total {
                    let (x, y) = ((issued as u32) % w, (issued as u32) / w);
                    let mut ray = Ray { x, y, dir: ray_dir(a, regs, w, h, x, y), pos: regs.eye, depth: a.zero(), iter: 0, status: Status::Active };
                    run(&mut ray);
                    next = Some(ray);
                    issued += 1;
                }
            }
        }
        ring[slot] = next;
        n += 1;
    }
    ModelFrame {
        width: w,
        height: h,
        pixels: out.into_iter().map(|p| p.expect("every pixel leaves exactly once")).collect(),
        // the last pixel leaves at decision cycle n; colour takes 2 more, the counter one
        cycles: last_leave + 3,
        reentries,
        iter_sum,
        hits,
        trip: trip as u32,
    }
}

/// Marching constants of the bit-exact model.
pub fn fp_regs(r: &RegBits) -> MarchRegs<u32> {
    MarchRegs { eye: r.eye, m: r.look_at, zplane: r.zplane, eps: r.eps, max_depth: r.max_depth, params: r.params, rep: r.rep_power, cap: r.iter_cap }
}

/// Render bit-exactly as the RTL would with these registers.
pub fn render_fp(scene: FpgaScene, r: &RegBits, cores: u32) -> ModelFrame<u32> {
    render(Fp(r.fmt), scene, &fp_regs(r), (r.shifts, r.enables, r.shade), r.width, r.height, cores)
}

/// The per-pixel record file the harness writes (`go FILE`), for `cmp`.
pub fn records(f: &ModelFrame<u32>) -> String {
    let mut s = String::with_capacity(f.pixels.len() * 32);
    for (i, p) in f.pixels.iter().enumerate() {
        let (x, y) = (i as u32 % f.width, i as u32 / f.width);
        let rgb = (u32::from(p.rgb[0]) << 16) | (u32::from(p.rgb[1]) << 8) | u32::from(p.rgb[2]);
        let _ = writeln!(s, "{x:x} {y:x} {:x} {:x} {:08x} {rgb:06x}", p.status as u32, p.iter, p.depth);
    }
    s
}

/// The statistics line fields the harness prints after `frame`.
pub fn stats_line(f: &ModelFrame<u32>) -> String {
    format!("{} {} {} {} {} {} {}", f.width, f.height, f.cycles, f.reentries, f.iter_sum, f.hits, f.trip)
}
