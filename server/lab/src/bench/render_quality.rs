//! `raybeat bench render --quality`: speed against accuracy. Per scene, every quality level
//! and every switch of `RenderOptions` alone (each against the defaults): median frame time
//! (all variants interleaved in each round, so they share the machine's load), SDF
//! evaluations per pixel (exact counts), and mean FLIP against a converged reference. One
//! chart per scene (frame time against FLIP), a line per switch from the defaults through
//! its settings.

use super::chart::{this_command, Chart, Point, Series};
use crate::render::flip::mean_flip;
use crate::stats::median;
use raybeat_core::scene::catalog;
use raybeat_core::ParamFrame;
use raybeat_render::{RenderOptions, RenderOutput, Renderer};
use std::path::Path;

/// The converged reference: 16 samples in every pixel, a 0.1-footprint hit threshold, 1024
/// steps at a quarter of the scene's safe step, no over-relaxation or cone, shadow rays
/// with 512 steps of at most 0.1 (the AO estimate is the same 5 taps: it is a definition,
/// not a sampled integral).
pub fn reference_options(scene: &str) -> RenderOptions {
    let l = catalog().get(scene).map(|s| s.lipschitz).unwrap_or(1.0).max(1.0);
    RenderOptions {
        cone: false,
        max_steps: Some(1024),
        hit_px: Some(0.1),
        step_scale: Some(0.25 / l),
        omega: 1.0,
        shadow_omega: 1.0,
        cone_omega: 1.0,
        shadow_steps: 512,
        shadow_max_step: 0.1,
        aa: 16,
        aa_contrast: -1.0,
        ..Default::default()
    }
}

/// One point of the chart: a family (the switch) and its setting.
struct Variant {
    family: &'static str,
    setting: String,
    opts: RenderOptions,
}

fn variants() -> Vec<Variant> {
    let d = RenderOptions::default();
    let v = |family: &'static str, setting: &str, opts: RenderOptions| Variant { family, setting: setting.to_string(), opts };
    let mut out = vec![v("level", "default", d.clone())];
    for (name, _) in raybeat_render::LEVELS.iter().filter(|(n, _)| *n != "default") {
        out.push(v("level", name, RenderOptions::level(name).expect("listed level")));
    }
    for omega in [1.0f32, 1.9] {
        out.push(v("omega (primary, reflection)", &format!("omega {omega}"), RenderOptions { omega, ..d.clone() }));
    }
    out.push(v("shadow omega", "shadow omega 1.6", RenderOptions { shadow_omega: 1.6, ..d.clone() }));
    out.push(v("cone omega", "cone omega 1.6", RenderOptions { cone_omega: 1.6, ..d.clone() }));
    for steps in [32u32, 24] {
        out.push(v("shadow steps", &format!("{steps} shadow steps"), RenderOptions { shadow_steps: steps, ..d.clone() }));
    }
    out.push(v("shadow step", "shadow step <= 1.5", RenderOptions { shadow_max_step: 1.5, ..d.clone() }));
    for taps in [3u32, 2] {
        out.push(v("AO taps", &format!("{taps} AO taps"), RenderOptions { ao_taps: taps, ..d.clone() }));
    }
    out.push(v("reflection AO", "no reflection AO", RenderOptions { reflection_ao: false, ..d.clone() }));
    out.push(v("reflection min", "reflect if > 0.1", RenderOptions { reflection_min: 0.1, ..d.clone() }));
    for steps in [40u32, 20] {
        out.push(v("reflection steps", &format!("{steps} reflection steps"), RenderOptions { reflection_steps: Some(steps), ..d.clone() }));
    }
    out.push(v("reflection hit", "reflection hit x2", RenderOptions { reflection_hit_scale: 2.0, ..d.clone() }));
    for hit in [0.5f32, 0.25, 0.15] {
        out.push(v("hit threshold", &format!("hit {hit} px"), RenderOptions { hit_px: Some(hit), ..d.clone() }));
    }
    for aa in [2u32, 4, 8] {
        out.push(v("AA samples", &format!("AA {aa}"), RenderOptions { aa, ..d.clone() }));
    }
    out.push(v("AA + hit threshold", "AA 4 hit 0.25 px", RenderOptions { aa: 4, hit_px: Some(0.25), ..d.clone() }));
    let aa = RenderOptions::level("aa").expect("listed level");
    out.push(v("aa flag contrast", "aa, contrast 0.2", RenderOptions { aa_contrast: 0.2, ..aa.clone() }));
    // The aa level's extra samples skip bounces off surfaces reflecting <= 0.1; against it,
    // samples that reflect wherever the centre ray does, and samples that never reflect.
    out.push(v("aa samples' bounces", "aa samples reflect all", RenderOptions { aa_reflection_min: 0.0, ..aa.clone() }));
    out.push(v("aa samples' bounces", "aa samples never reflect", RenderOptions { aa_reflection_min: 1.0, ..aa.clone() }));
    out
}

struct Measured {
    ms: f64,
    out: RenderOutput,
    flip: f64,
}

pub fn run(r: &mut Renderer, names: &[String], frames: &[ParamFrame], w: u32, h: u32, runs: usize, chart: &Path, images: Option<&Path>, only: Option<&str>) -> anyhow::Result<()> {
    // The defaults always come first: every ratio is against them.
    let vs: Vec<Variant> = variants()
        .into_iter()
        .enumerate()
        .filter(|(k, v)| *k == 0 || only.is_none_or(|o| o.split(',').any(|x| x.trim() == v.setting)))
        .map(|(_, v)| v)
        .collect();
    println!("Speed against accuracy: {w}x{h}, mean FLIP against a converged reference (16 samples per pixel, hit 0.1 px, 1024 steps of 1/4, 512 shadow steps), {runs} interleaved rounds, median ms");
    println!();
    println!("| scene | variant | ms | speed-up | all evals/px | fewer evals | primary+cone | normal | shadow | AO | reflection | mean FLIP | FLIP / default |");
    println!("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for (name, f) in names.iter().zip(frames) {
        let reference = r.render(name, f, w, h, &reference_options(name))?;
        for v in &vs {
            r.render(name, f, w, h, &v.opts)?; // warm-up: pipelines, first-touch allocations
        }
        let mut times = vec![Vec::new(); vs.len()];
        let mut last: Vec<Option<RenderOutput>> = vec![None; vs.len()];
        for _ in 0..runs {
            for (k, v) in vs.iter().enumerate() {
                let o = r.render(name, f, w, h, &v.opts)?;
                times[k].push(o.gpu_ms);
                last[k] = Some(o);
            }
        }
        let measured: Vec<Measured> = times
            .into_iter()
            .zip(last)
            .map(|(t, o)| {
                let out = o.expect("runs >= 1");
                let flip = mean_flip(&reference.rgba, &out.rgba, w, h);
                Measured { ms: median(t), out, flip }
            })
            .collect();
        if let Some(dir) = images {
            std::fs::create_dir_all(dir)?;
            raybeat_render::png::write_png(&dir.join(format!("{name}-reference.png")), w, h, &reference.rgba)?;
            for (v, m) in vs.iter().zip(&measured) {
                let file = format!("{name}-{}.png", v.setting.replace(|c: char| !c.is_ascii_alphanumeric(), "_"));
                raybeat_render::png::write_png(&dir.join(file), w, h, &m.out.rgba)?;
            }
        }
        let base = &measured[0];
        for (v, m) in vs.iter().zip(&measured) {
            let s = &m.out.stats;
            let px = s.pixels as f64;
            println!(
                "| {name} | {} | {:.1} | {:.2}x | {:.1} | {:.2}x | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.4} | {:.2} |",
                v.setting,
                m.ms,
                base.ms / m.ms,
                s.total_per_pixel(),
                base.out.stats.total_per_pixel() / s.total_per_pixel(),
                s.primary_with_cone_per_pixel(),
                s.normal as f64 / px,
                s.shadow as f64 / px,
                s.ao as f64 / px,
                s.reflection as f64 / px,
                m.flip,
                m.flip / base.flip
            );
        }
        write_chart(chart, name, w, h, &vs, &measured)?;
    }
    Ok(())
}

/// `docs/charts/render-speed-vs-flip.json` -> `render-speed-vs-flip-menger.json`.
pub fn scene_chart_path(chart: &Path, scene: &str) -> std::path::PathBuf {
    let stem = chart.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "render-speed-vs-flip".into());
    chart.with_file_name(format!("{stem}-{scene}.json"))
}

/// One line per family: the levels in order, each switch from the defaults through its settings.
fn write_chart(chart: &Path, scene: &str, w: u32, h: u32, vs: &[Variant], ms: &[Measured]) -> anyhow::Result<()> {
    let point = |k: usize| Point { x: ms[k].ms, y: ms[k].flip, label: vs[k].setting.clone() };
    let mut families: Vec<&str> = Vec::new();
    for v in vs {
        if !families.contains(&v.family) {
            families.push(v.family);
        }
    }
    let series = families
        .iter()
        .map(|fam| {
            let mut points = Vec::new();
            if *fam != "level" {
                points.push(Point { label: String::new(), ..point(0) });
            }
            points.extend((0..vs.len()).filter(|&k| vs[k].family == *fam).map(point));
            Series { name: fam.to_string(), points }
        })
        .collect();
    let c = Chart {
        title: format!("{scene} {w}x{h}: frame time against FLIP to a 16-sample converged reference"),
        x_label: "ms per frame (lavapipe, median)".into(),
        y_label: "mean FLIP".into(),
        label_name: "variant".into(),
        source: this_command(),
        series,
    };
    c.write(&scene_chart_path(chart, scene))?;
    Ok(())
}
