//! `raybeat bench render`: per scene, cone marching on against off (median ms per frame,
//! SDF evaluations per pixel per pass, image difference); with `--quality`, speed against
//! accuracy of every quality level and switch (`render_quality.rs`: FLIP to a converged
//! reference; the charts' data as JSON, drawn to SVG and PNG by scripts/charts/draw.py).

use clap::Args;
use crate::render::compare;
use crate::render::synthetic::synthetic_frame;
use raybeat_render::{gpu, RenderOptions, RenderOutput, Renderer};
use raybeat_core::rig::Rig;
use raybeat_core::scene::catalog;
use raybeat_core::{Error, ParamFrame};
use std::collections::BTreeMap;
use std::path::PathBuf;

use crate::stats::median;

#[derive(Args, Debug)]
pub struct BenchRenderArgs {
    /// Comma-separated scenes (default: all).
    #[arg(long)]
    pub scenes: Option<String>,
    #[arg(long, default_value = "640x360")]
    pub size: String,
    /// Timed renders per mode and scene (cone on and off interleaved); the median is quoted.
    #[arg(long, default_value_t = 5)]
    pub runs: usize,
    /// Song time of the synthetic frame.
    #[arg(long, default_value_t = 4.0)]
    pub time: f64,
    /// Instead of cone on/off: speed against accuracy of every quality level and switch
    /// (FLIP to a converged reference), with one chart per scene.
    #[arg(long)]
    pub quality: bool,
    /// Chart data of --quality: PATH.json becomes PATH-<scene>.json per scene (SVG and PNG
    /// beside each where python3 has matplotlib).
    #[arg(long, default_value = "docs/charts/render-speed-vs-flip.json")]
    pub chart: PathBuf,
    /// With --quality: only these variants (comma-separated settings as the table names
    /// them, e.g. "fast,AA 2"); the defaults are always measured.
    #[arg(long)]
    pub variants: Option<String>,
    /// With --quality: also write the reference and every variant's image as PNG here.
    #[arg(long)]
    pub images: Option<PathBuf>,
    /// Cone tile size K in pixels.
    #[arg(long, default_value_t = RenderOptions::default().cone_tile)]
    pub tile: u32,
    /// Instead of timing: attribute the cone on/off differences per scene (see bench_render_diagnose).
    #[arg(long)]
    pub diagnose: bool,
}


fn resolved(scene: &str, t: f64) -> ParamFrame {
    let mut f = synthetic_frame(t);
    Rig::for_scene(catalog().get(scene).expect("scene from catalog")).resolve(&mut f, &BTreeMap::new());
    f
}

pub fn run(a: BenchRenderArgs) -> anyhow::Result<()> {
    let (w, h) = a
        .size
        .split_once('x')
        .and_then(|(w, h)| Some((w.parse::<u32>().ok()?, h.parse::<u32>().ok()?)))
        .ok_or_else(|| Error::bad_input("--size", "expected WxH"))?;
    let names: Vec<String> = match &a.scenes {
        Some(s) => s.split(',').map(|x| x.trim().to_string()).collect(),
        None => catalog().names().map(String::from).collect(),
    };
    for n in &names {
        catalog().require(n)?;
    }
    if a.runs == 0 {
        return Err(Error::bad_input("--runs", "must be >= 1").into());
    }
    let (device, queue, info) = gpu::headless_device_info()?;
    let mut r = Renderer::new(device, queue);
    let base = RenderOptions { cone_tile: a.tile, ..Default::default() };
    if a.diagnose {
        println!("adapter: {} ({:?}, {:?}); synthetic frame at t = {} s", info.name, info.device_type, info.backend, a.time);
        for name in &names {
            super::render_diagnose::diagnose(&mut r, name, &resolved(name, a.time), w, h, &base)?;
        }
        return Ok(());
    }
    if a.quality {
        println!("adapter: {} ({:?}, {:?}); synthetic frame at t = {} s", info.name, info.device_type, info.backend, a.time);
        let frames: Vec<ParamFrame> = names.iter().map(|n| resolved(n, a.time)).collect();
        return super::render_quality::run(&mut r, &names, &frames, w, h, a.runs, &a.chart, a.images.as_deref(), a.variants.as_deref());
    }
    println!("adapter: {} ({:?}, {:?}); {w}x{h}; synthetic frame at t = {} s; {} runs per mode, median", info.name, info.device_type, info.backend, a.time, a.runs);
    println!();
    println!("| scene | open | ms cone off | ms cone on | speed-up | primary evals/px off | primary+cone evals/px on | cone evals/px | fewer primary evals | all evals/px off | on | bound if primary were free | px > 2/255 | mean abs diff | max diff |");
    println!("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let on = RenderOptions { cone: true, ..base.clone() };
    let off = RenderOptions { cone: false, ..base.clone() };
    for name in &names {
        let f = resolved(name, a.time);
        // Warm-up (pipeline compilation, first-touch allocations) outside the timing.
        r.render(name, &f, w, h, &on)?;
        r.render(name, &f, w, h, &off)?;
        let mut t_on = Vec::new();
        let mut t_off = Vec::new();
        let mut last: Option<(RenderOutput, RenderOutput)> = None;
        for _ in 0..a.runs {
            let x = r.render(name, &f, w, h, &off)?;
            let y = r.render(name, &f, w, h, &on)?;
            t_off.push(x.gpu_ms);
            t_on.push(y.gpu_ms);
            last = Some((x, y));
        }
        let (x, y) = last.expect("runs >= 1");
        let d = compare::diff(&x.rgba, &y.rgba, 2);
        let (m_off, m_on) = (median(t_off), median(t_on));
        let p_off = x.stats.primary_per_pixel();
        let p_on = y.stats.primary_with_cone_per_pixel();
        println!(
            "| {name} | {} | {:.1} | {:.1} | {:.2}x | {:.1} | {:.1} | {:.2} | {:.0}% | {:.1} | {:.1} | {:.2}x | {:.3}% | {:.3} | {} |",
            if catalog().get(name).map(|s| s.open).unwrap_or(false) { "yes" } else { "no" },
            m_off,
            m_on,
            m_off / m_on,
            p_off,
            p_on,
            y.stats.cone_per_pixel(),
            100.0 * (1.0 - p_on / p_off),
            x.stats.total_per_pixel(),
            y.stats.total_per_pixel(),
            // Amdahl in evaluations: the frame's speed-up if primary marching cost nothing.
            x.stats.total_per_pixel() / (x.stats.total_per_pixel() - p_off).max(1e-9),
            100.0 * d.frac_over,
            d.mean_abs,
            d.max
        );
    }
    println!();
    println!("Per-pass SDF evaluations per pixel (cone on), last run:");
    println!("| scene | cone | primary | normal | shadow | AO | reflection | total | rays out of steps |");
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for name in &names {
        let y = r.render(name, &resolved(name, a.time), w, h, &on)?;
        let s = y.stats;
        let px = s.pixels as f64;
        println!(
            "| {name} | {:.2} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {} |",
            s.cone as f64 / px,
            s.primary as f64 / px,
            s.normal as f64 / px,
            s.shadow as f64 / px,
            s.ao as f64 / px,
            s.reflection as f64 / px,
            s.total_per_pixel(),
            s.exhausted
        );
    }
    Ok(())
}
