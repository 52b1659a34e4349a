//! `raybeat bench fpga`: the Verilator model's speed, cycles per frame against chained
//! cores (software model of the ring), and fidelity against the f32 WGSL reference.

use clap::Args;
use raybeat_core::Error;
use raybeat_fpga::float::{Fmt, FP27};
use raybeat_fpga::gpu::render_fp;
use raybeat_fpga::model::{build, default_cache_dir, Harness, ModelSpec};
use raybeat_fpga::registers::Registers;
use raybeat_fpga::sdf::FpgaScene;
use raybeat_core::size::parse_size;
use std::time::Instant;

use super::chart::{this_command, Chart, Point, Series};
use crate::stats::median;

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Sections to run: speed, cores, fidelity, boards (comma separated; boards, the
    /// view's frames a second against K, is not in the default set: minutes of simulation).
    #[arg(long, default_value = "speed,cores,fidelity")]
    pub sections: String,
    /// Boards K for the boards section (default 1 to the core count).
    #[arg(long)]
    pub boards: Option<String>,
    /// View sizes for the boards section.
    #[arg(long, default_value = "160x120,320x240,640x480")]
    pub boards_sizes: String,
    /// Scenes for the boards section.
    #[arg(long, default_value = "box,crosses")]
    pub boards_scenes: String,
    /// Seconds each boards measurement counts frames (after its warm-up).
    #[arg(long, default_value_t = 8.0)]
    pub boards_seconds: f64,
    /// Chart of the boards section (data as .json, SVG + PNG beside it).
    #[arg(long)]
    pub boards_chart: Option<std::path::PathBuf>,
    /// Frames per Verilator measurement (the median is reported).
    #[arg(long, default_value_t = 3)]
    pub frames: usize,
    /// Core counts for the Verilator speed table.
    #[arg(long, default_value = "4,8")]
    pub speed_cores: String,
    /// Frame size of the fidelity comparison.
    #[arg(long, default_value = "320x240")]
    pub fidelity_size: String,
    /// Also run yosys for the cell counts of the fidelity table.
    #[arg(long)]
    pub synth: bool,
    /// Write the chart of the fidelity table: hit-mask disagreement against yosys
    /// flip-flop bits (with --synth) or against fraction bits, one line per scene; its data
    /// to this path (as .json), and SVG + PNG beside it where python3 has matplotlib.
    #[arg(long)]
    pub chart: Option<std::path::PathBuf>,
}

/// The source design's simulation speed and cycle counts (reference-notes.md).
const SOURCE_FPS: f64 = 0.6;
const SOURCE_CYCLES_BOX: u64 = 673_933;
const SOURCE_CYCLES_CROSSES: u64 = 1_132_145;

/// Cameras used by the fidelity table: the source's for box and crosses, close-ups otherwise.
pub fn bench_registers(scene: FpgaScene, w: u32, h: u32) -> Registers {
    let mut r = Registers::source_camera(scene, w, h);
    let eye = match scene {
        FpgaScene::Box | FpgaScene::Crosses => return r,
        FpgaScene::BoxMinusSphere => [2.5, 2.0, 3.0],
        FpgaScene::Shapes => [3.0, 2.0, -4.0],
        FpgaScene::Menger => [-1.8, 1.3, 2.4],
        FpgaScene::Sierpinski => [1.6, 1.2, 2.6],
    };
    r.eye = eye;
    r.look_at = raybeat_fpga::registers::look_at(eye, [0.0; 3], [0.0, 1.0, 0.0]).expect("fixed camera");
    r.zplane = h as f32 * 0.8;
    r
}


fn parse_list(s: &str, what: &str) -> raybeat_core::Result<Vec<u32>> {
    s.split(',').map(|x| x.trim().parse().map_err(|_| Error::bad_input(what, format!("'{x}' is not a number")))).collect()
}

pub fn bench(a: BenchArgs) -> anyhow::Result<()> {
    let sections: Vec<&str> = a.sections.split(',').map(str::trim).collect();
    for s in &sections {
        if !["speed", "cores", "fidelity", "boards"].contains(s) {
            return Err(Error::bad_input("--sections", format!("unknown section '{s}' (speed, cores, fidelity, boards)")).into());
        }
    }
    if a.frames == 0 {
        return Err(Error::bad_input("--frames", "must be at least 1").into());
    }
    if sections.contains(&"speed") {
        bench_speed(&parse_list(&a.speed_cores, "--speed-cores")?, a.frames)?;
    }
    if sections.contains(&"cores") {
        bench_cores();
    }
    if sections.contains(&"fidelity") {
        let (w, h) = parse_size(&a.fidelity_size, "--fidelity-size", 640, 480)?;
        bench_fidelity(w, h, a.synth, a.chart.as_deref())?;
    }
    if sections.contains(&"boards") {
        let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
        let ks: Vec<usize> = match &a.boards {
            Some(s) => parse_list(s, "--boards")?.into_iter().map(|k| k.max(1) as usize).collect(),
            None => (1..=cores).collect(),
        };
        let sizes = a
            .boards_sizes
            .split(',')
            .map(|s| raybeat_fpga::registers::parse_view_size(s.trim()))
            .collect::<raybeat_core::Result<Vec<_>>>()?;
        let scenes = a.boards_scenes.split(',').map(|s| FpgaScene::parse(s.trim())).collect::<raybeat_core::Result<Vec<_>>>()?;
        if !(a.boards_seconds > 0.0) {
            return Err(Error::bad_input("--boards-seconds", "must be positive").into());
        }
        super::fpga_boards::bench_boards(&scenes, &sizes, &ks, a.boards_seconds, a.boards_chart.as_deref())?;
    }
    Ok(())
}

fn bench_speed(cores: &[u32], frames: usize) -> anyhow::Result<()> {
    println!("## Verilator speed at 640x480, source camera and thresholds (median of {frames} frames)\n");
    println!("fps from the simulator's own CPU time (user + system, /proc), wall time beside it: on a busy machine wall time includes waiting for a core.\n");
    println!("| scene | cores | cycles/frame | source cycles | CPU s/frame | fps (CPU) | x source 0.6 fps | wall s/frame | Mcycles/s (CPU) |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for (scene, source_cycles) in [(FpgaScene::Box, SOURCE_CYCLES_BOX), (FpgaScene::Crosses, SOURCE_CYCLES_CROSSES)] {
        for &c in cores {
            let exe = build(ModelSpec { scene, cores: c, frac: 18, quick_build: false }, &default_cache_dir())?;
            let mut hs = Harness::spawn(&exe)?;
            let bits = Registers::source_camera(scene, 640, 480).bits(FP27);
            let mut times = Vec::new();
            let mut cpu = Vec::new();
            let mut cycles = 0;
            for _ in 0..frames {
                let c0 = hs.cpu_seconds().unwrap_or(0.0);
                let t0 = Instant::now();
                let f = hs.render(&bits, None)?;
                times.push(t0.elapsed().as_secs_f64());
                cpu.push(hs.cpu_seconds().unwrap_or(0.0) - c0);
                cycles = f.cycles;
            }
            let (t, tc) = (median(times), median(cpu).max(0.01));
            println!(
                "| {} | {c} | {cycles} | {source_cycles} | {tc:.2} | {:.2} | {:.2} | {t:.2} | {:.2} |",
                scene.name(),
                1.0 / tc,
                1.0 / tc / SOURCE_FPS,
                cycles as f64 / tc / 1e6
            );
        }
    }
    println!();
    Ok(())
}

fn bench_cores() {
    println!("## Cycles per frame against chained cores, 640x480, source camera (cycle-exact software model of the ring)\n");
    println!("| cores | trip (box) | box cycles | box re-entries | trip (crosses) | crosses cycles | crosses re-entries |");
    println!("|---|---|---|---|---|---|---|");
    for c in 1..=8 {
        let fb = render_fp(FpgaScene::Box, &Registers::source_camera(FpgaScene::Box, 640, 480).bits(FP27), c);
        let fc = render_fp(FpgaScene::Crosses, &Registers::source_camera(FpgaScene::Crosses, 640, 480).bits(FP27), c);
        println!("| {c} | {} | {} | {} | {} | {} | {} |", fb.trip, fb.cycles, fb.reentries, fc.trip, fc.cycles, fc.reentries);
    }
    println!();
}

/// The number after `key` in a "cells N mul M ff F mem B" line.
fn field_after(line: &str, key: &str) -> Option<f64> {
    let mut it = line.split_whitespace();
    it.position(|w| w == key)?;
    it.next()?.parse().ok()
}

fn synth_cells(scene: FpgaScene, frac: u32) -> Option<String> {
    let out = std::process::Command::new("make")
        .args(["-s", "-C"])
        .arg(raybeat_fpga::model::rtl_dir())
        .args(["synth", &format!("SCENE={}", scene.name()), "CORES=1", &format!("FRAC={frac}")])
        .output()
        .ok()?;
    let text = String::from_utf8_lossy(&out.stdout);
    // synth_summary.py prints "cells N mul M ff F mem B"
    text.lines().find(|l| l.starts_with("cells")).map(|l| l.to_string())
}

fn bench_fidelity(w: u32, h: u32, synth: bool, chart: Option<&std::path::Path>) -> anyhow::Result<()> {
    use raybeat_fpga::arith::{Arith, Fp};
    use raybeat_fpga::gpu::{fp_regs, march_pixel, Status};
    use crate::fpga::reference::Reference;
    println!("## Fidelity against the f32 WGSL reference (lavapipe), {w}x{h}\n");
    println!("hit-mask agreement: pixels where both say hit or both say not-hit; depth error: mean |depth - f32 depth| over pixels both hit.\n");
    println!("| scene | fraction bits | hit-mask agreement | mean depth error | mean steps | f32 mean steps |{}", if synth { " yosys, 1 core: cells / $mul / $add+$sub / flip-flop bits |" } else { "" });
    println!("|---|---|---|---|---|---|{}", if synth { "---|" } else { "" });
    let reference = Reference::new()?;
    let mut series = Vec::new();
    for scene in FpgaScene::ALL {
        let mut points = Vec::new();
        let regs = bench_registers(scene, w, h);
        let want = reference.render(scene, &regs)?;
        let f32_steps = want.iter().map(|p| f64::from(p.iter)).sum::<f64>() / want.len() as f64;
        for frac in [10, 14, 18, 23] {
            let fmt = Fmt::new(frac);
            let bits = regs.bits(fmt);
            let mr = fp_regs(&bits);
            let (mut agree, mut both, mut err, mut steps) = (0u64, 0u64, 0f64, 0u64);
            for (i, r) in want.iter().enumerate() {
                let (x, y) = (i as u32 % w, i as u32 / w);
                let (st, it, d) = march_pixel(Fp(fmt), scene, &mr, w, h, x, y);
                steps += u64::from(it);
                let (hit, rhit) = (st == Status::Hit, r.status == Status::Hit);
                agree += u64::from(hit == rhit);
                if hit && rhit {
                    both += 1;
                    err += (Fp(fmt).to_f64(d) - f64::from(r.depth)).abs();
                }
            }
            let n = want.len() as f64;
            let yosys = if synth { synth_cells(scene, frac) } else { None };
            let cells = match yosys.as_deref() {
                _ if !synth => String::new(),
                None => " yosys failed |".into(),
                Some(l) => {
                    let f = |k| field_after(l, k).map_or("?".into(), |v| format!("{v:.0}"));
                    format!(" {} / {} / {} / {} |", f("cells"), f("mul"), f("addsub"), f("ff"))
                }
            };
            // x: the flip-flop bits yosys counts when asked for, else the fraction width
            let ff = yosys.as_deref().and_then(|l| field_after(l, "ff"));
            if !synth || ff.is_some() {
                points.push(Point { x: ff.unwrap_or(f64::from(frac)), y: 100.0 * (1.0 - agree as f64 / n), label: frac.to_string() });
            }
            println!(
                "| {} | {frac} | {:.2}% | {:.5} | {:.2} | {f32_steps:.2} |{cells}",
                scene.name(),
                100.0 * agree as f64 / n,
                if both > 0 { err / both as f64 } else { 0.0 },
                steps as f64 / n
            );
        }
        series.push(Series { name: scene.name().to_string(), points });
    }
    println!();
    if let Some(path) = chart {
        let x_label = if synth { "flip-flop bits (yosys, 1 core)" } else { "fraction bits" };
        let c = Chart {
            title: format!("FPGA model against f32 WGSL, {w}x{h}: hit-mask disagreement against hardware"),
            x_label: x_label.into(),
            y_label: "pixels whose hit/miss differs (%)".into(),
            label_name: "fraction bits".into(),
            source: this_command(),
            series,
        };
        c.write(path)?;
    }
    Ok(())
}
