//! `raybeat bench render --diagnose`: where cone on and off differ, and why. Per scene it
//! attributes the pixel differences to shading effects (by turning reflections, shadows, AO
//! and bloom off in both renders), splits the primary hits into same / moved / flipped, and
//! checks the cone's start against the cone-off hit distance (a non-conservative cone would
//! start some ray beyond the surface that ray hits without it).

use crate::render::compare;
use raybeat_render::{RenderOptions, Renderer};
use raybeat_core::ParamFrame;

struct Variant {
    name: &'static str,
    opts: RenderOptions,
}

fn variants(base: &RenderOptions) -> Vec<Variant> {
    let plain = RenderOptions { reflections: Some(0), ..base.clone() };
    let direct = RenderOptions { shadows: false, ao: false, ..plain.clone() };
    let flat = RenderOptions { bloom: false, ..direct.clone() };
    vec![
        Variant { name: "full", opts: base.clone() },
        Variant { name: "no reflections", opts: plain },
        Variant { name: "+ no shadows, no AO", opts: direct },
        Variant { name: "+ no bloom", opts: flat },
    ]
}

/// Prints one markdown table for `scene`.
pub fn diagnose(r: &mut Renderer, scene: &str, f: &ParamFrame, w: u32, h: u32, base: &RenderOptions) -> anyhow::Result<()> {
    println!();
    println!("Diagnosis: {scene} {w}x{h}, cone on (K = {}) against off", base.cone_tile);
    println!("| shading | px > 2/255 | mean abs | hit/miss flips | hit moved > 0.2% | hit same | cone start beyond the off hit | primary evals/px off | on | cone | rays out of steps off | on |");
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for v in variants(base) {
        let on = r.render(scene, f, w, h, &RenderOptions { cone: true, read_hdr: true, read_cone: true, ..v.opts.clone() })?;
        let off = r.render(scene, f, w, h, &RenderOptions { cone: false, read_hdr: true, ..v.opts.clone() })?;
        let d = compare::diff(&on.rgba, &off.rgba, 2);
        let (a, b) = (on.hdr.as_ref().expect("hdr read"), off.hdr.as_ref().expect("hdr read"));
        let cone = on.cone.as_ref().expect("cone read");
        let k = base.cone_tile as usize;
        let tiles_x = (w as usize).div_ceil(k);
        let n = a.len() as f64;
        let (mut flips, mut moved, mut same, mut beyond) = (0usize, 0usize, 0usize, 0usize);
        for (i, (x, y)) in a.iter().zip(b).enumerate() {
            let (hx, hy) = (x[3] >= 0.0, y[3] >= 0.0);
            if hx != hy {
                flips += 1;
            } else if hx {
                // Hit distances are stored as f16 (relative precision 1e-3).
                if (x[3] - y[3]).abs() > 2e-3 * y[3].max(1e-3) {
                    moved += 1;
                } else {
                    same += 1;
                }
            }
            let (px, py) = (i % w as usize, i / w as usize);
            let start = cone[(py / k) * tiles_x + px / k];
            if hy && start > y[3] * 1.002 + 1e-3 {
                beyond += 1;
            }
        }
        println!(
            "| {} | {:.3}% | {:.3} | {:.3}% | {:.3}% | {:.2}% | {} | {:.1} | {:.1} | {:.2} | {:.2}% | {:.2}% |",
            v.name,
            100.0 * d.frac_over,
            d.mean_abs,
            100.0 * flips as f64 / n,
            100.0 * moved as f64 / n,
            100.0 * same as f64 / n,
            beyond,
            off.stats.primary_per_pixel(),
            on.stats.primary_per_pixel(),
            on.stats.cone_per_pixel(),
            100.0 * off.stats.exhausted as f64 / n,
            100.0 * on.stats.exhausted as f64 / n
        );
    }
    Ok(())
}
