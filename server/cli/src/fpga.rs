//! `raybeat fpga ...`: render a frame on the Verilator GPU model (or its software model) and
//! write the RTL test vectors.

use anyhow::Context;
use clap::{Args, Subcommand};
use raybeat_fpga::float::{Fmt, FP27};
use raybeat_fpga::gpu::render_fp;
use raybeat_fpga::model::{build, default_cache_dir, Harness, ModelSpec};
use raybeat_fpga::registers::Registers;
use raybeat_fpga::sdf::FpgaScene;
use raybeat_lab::fpga::vectors::{write_float_vectors, COMMITTED, SEED};
use raybeat_core::{Error, ParamFrame};
use std::path::PathBuf;
use raybeat_core::size::parse_size;
use std::time::Instant;

use super::song_frames::{load_song, settled_frame};
use raybeat_core::rig::Rig;
use raybeat_core::scene::catalog;
use std::collections::BTreeMap;

#[derive(Args, Debug)]
pub struct FpgaArgs {
    #[command(subcommand)]
    pub cmd: FpgaCommand,
}

#[derive(Subcommand, Debug)]
pub enum FpgaCommand {
    /// Render one frame on the Verilator model and print its cycle count.
    Render(RenderArgs),
    /// Write the float test vectors (and the GPU frame vectors) the RTL testbenches check.
    Vectors {
        /// Output folder.
        #[arg(long, default_value = "tests/vectors")]
        out: PathBuf,
    },
}

#[derive(Args, Debug)]
pub struct RenderArgs {
    /// Scene: a name (or alias) of rtl/scenes/scenes.json, e.g. box, crosses, menger.
    #[arg(long)]
    pub scene: String,
    /// Song time in seconds (drives the frame the registers come from).
    #[arg(long, default_value_t = 0.0)]
    pub time: f64,
    /// Analyse this song for the frame (mood, beat and the rig of the scene's WebGPU scene drive it).
    #[arg(long)]
    pub song: Option<PathBuf>,
    /// Use the bundled demo song.
    #[arg(long, conflicts_with = "song")]
    pub demo: bool,
    /// Frame size WxH, at most 640x480.
    #[arg(long, default_value = "640x480")]
    pub size: String,
    /// Chained marching cores of the model (8 meets the source's cycle counts).
    #[arg(long, default_value_t = 8)]
    pub cores: u32,
    /// Use the source design's fixed camera, (-3,-4,-5) looking at the origin, 53° FOV.
    #[arg(long)]
    pub source_camera: bool,
    /// Render on the bit-exact software model instead of Verilator.
    #[arg(long)]
    pub software: bool,
    /// Output PNG.
    #[arg(long)]
    pub out: PathBuf,
}


/// The registers for a render: the source camera, or those of the frame at `time` (of the
/// song's pipeline with --song/--demo, else a silent frame). The camera comes from the rig
/// of the scene's WebGPU scene where that has the same geometry
/// ([`FpgaScene::webgpu_rig_scene`]), run over the seconds before `time` so its smoothing
/// settles; box, shapes and the single Menger sponge take the source's eye orbiting the origin.
fn registers(a: &RenderArgs, scene: FpgaScene, w: u32, h: u32) -> anyhow::Result<Registers> {
    if !a.time.is_finite() || a.time < 0.0 {
        return Err(Error::bad_input("--time", "must be a finite number of seconds >= 0").into());
    }
    if a.source_camera {
        return Ok(Registers::source_camera(scene, w, h));
    }
    let song = load_song(a.song.as_deref(), a.demo)?;
    let frame_at = |t: f64| song.as_ref().map(|s| s.frame_at(t)).unwrap_or_else(|| ParamFrame::silent(t));
    let frame = match scene.webgpu_rig_scene() {
        Some(webgpu) => settled_frame(&mut Rig::for_scene(catalog().require(webgpu)?), frame_at, a.time, &BTreeMap::new()),
        None => {
            let mut f = frame_at(a.time);
            f.scene.clear();
            f.camera = Registers::orbit_camera(scene, a.time);
            f
        }
    };
    let mut r = Registers::from_frame(&frame, scene.name());
    let fov = frame.camera.fov_y;
    r.width = w;
    r.height = h;
    r.zplane = (h as f32 / 2.0) / (fov / 2.0).tan();
    Ok(r)
}

fn write_png(path: &PathBuf, w: u32, h: u32, rgb: Vec<u8>) -> anyhow::Result<()> {
    let img = image::RgbImage::from_raw(w, h, rgb).context("frame size mismatch")?;
    img.save(path).map_err(|e| Error::user_file(path, std::io::Error::other(e)))?;
    Ok(())
}

pub fn run(args: FpgaArgs) -> anyhow::Result<()> {
    match args.cmd {
        FpgaCommand::Render(a) => {
            let scene = FpgaScene::parse(&a.scene)?;
            let (w, h) = parse_size(&a.size, "--size", 640, 480)?;
            if !(1..=16).contains(&a.cores) {
                return Err(Error::bad_input("--cores", "must be 1..16").into());
            }
            let regs = registers(&a, scene, w, h)?;
            regs.validate()?;
            let bits = regs.bits(FP27);
            let t0 = Instant::now();
            let (rgb, cycles, reentries, mean_iter, what) = if a.software {
                let f = render_fp(scene, &bits, a.cores);
                let m = f.mean_iterations();
                (f.rgb(), f.cycles, f.reentries, m, "software model")
            } else {
                let exe = build(ModelSpec { scene, cores: a.cores, frac: 18, quick_build: false }, &default_cache_dir())?;
                let mut hs = Harness::spawn(&exe)?;
                let f = hs.render(&bits, None)?;
                let m = f.mean_iterations();
                (f.rgb, f.cycles, f.reentries, m, "Verilator model")
            };
            let ms = t0.elapsed().as_secs_f64() * 1e3;
            write_png(&a.out, w, h, rgb)?;
            println!("{cycles} cycles");
            eprintln!(
                "{} {}x{} on the {what} ({} cores): {cycles} cycles, {reentries} re-entries, {mean_iter:.2} steps per pixel, {ms:.0} ms -> {}",
                scene.name(),
                w,
                h,
                a.cores,
                a.out.display()
            );
            Ok(())
        }
        FpgaCommand::Vectors { out } => {
            for (frac, n) in COMMITTED {
                let d = write_float_vectors(&out, Fmt::new(frac), n, SEED)?;
                println!("{}", d.display());
            }
            for d in raybeat_lab::fpga::vectors::write_gpu_vectors(&out)? {
                println!("{}", d.display());
            }
            Ok(())
        }
    }
}
