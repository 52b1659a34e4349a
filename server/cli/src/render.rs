//! `raybeat render`: one frame (PNG), a PNG sequence (DIR/) or an mp4 (via ffmpeg, with the
//! song's audio) of a scene, each frame taken from the song's pipeline output (Analyzer and
//! mood) at its song time and resolved by the scene's rig; or, with `--sheet`, a contact
//! sheet of every scene under every mood configuration (`render_sheet.rs`).

use anyhow::Context;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use raybeat_core::size::parse_size;
use raybeat_render::{gpu, png, video, RenderOptions, Renderer, MAX_SIZE};
use raybeat_core::rig::Rig;
use raybeat_core::scene::catalog;
use raybeat_core::{Error, ParamFrame};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::song_frames::{load_song, settled_frame};

#[derive(Args, Debug)]
pub struct RenderArgs {
    /// Scene name (see `raybeat scenes`).
    #[arg(long, default_value = "menger")]
    pub scene: String,
    /// Song time of a single frame (default 0) or of the sheet's frames (default 10), seconds.
    #[arg(long)]
    pub time: Option<f64>,
    /// Audio file to analyse (wav, mp3, flac, ogg, ...).
    #[arg(long, conflicts_with = "demo")]
    pub song: Option<PathBuf>,
    /// Use the built-in demo song.
    #[arg(long)]
    pub demo: bool,
    /// Output size WxH.
    #[arg(long, default_value = "1280x720")]
    pub size: String,
    /// Frames per second of a sequence or video.
    #[arg(long, default_value_t = 30)]
    pub fps: u32,
    /// Start and length (seconds) of a sequence or video; default the whole song.
    #[arg(long, default_value_t = 0.0)]
    pub start: f64,
    #[arg(long)]
    pub duration: Option<f64>,
    /// frame.png (one frame), DIR/ (PNG sequence) or video.mp4.
    #[arg(long, required_unless_present = "sheet")]
    pub out: Option<PathBuf>,
    /// Write a contact sheet instead: every scene (rows) under every mood configuration
    /// (columns), labelled, to this PNG; prints each tile's luma span, channel balance and
    /// colourfulness.
    #[arg(long, conflicts_with_all = ["out", "frame", "scene", "size"])]
    pub sheet: Option<PathBuf>,
    /// Size of one contact-sheet tile, WxH.
    #[arg(long, default_value = "320x180")]
    pub tile: String,
    /// Parameter override name=value (repeatable).
    #[arg(long = "param", value_name = "NAME=VALUE")]
    pub params: Vec<String>,
    /// Disable the cone prepass.
    #[arg(long)]
    pub no_cone: bool,
    /// Quality level: default, fast, aa, fast-aa (`raybeat bench render --quality` measures
    /// each against a converged reference).
    #[arg(long, default_value = "default")]
    pub quality: String,
    /// Anti-aliasing samples of pixels whose neighbours differ (1 = off; default: the
    /// level's).
    #[arg(long)]
    pub aa: Option<u32>,
    /// Render exactly this ParamFrame (JSON, already resolved by a rig, e.g. one the server
    /// sent to the page) instead of analysing a song; its `scene` wins over --scene.
    #[arg(long, conflicts_with_all = ["song", "demo", "params"])]
    pub frame: Option<PathBuf>,
}


fn parse_overrides(items: &[String], rig: &Rig) -> Result<BTreeMap<String, f32>, Error> {
    let mut out = BTreeMap::new();
    for it in items {
        let (k, v) = it.split_once('=').ok_or_else(|| Error::bad_input("--param", format!("{it:?} is not NAME=VALUE")))?;
        let v: f32 = v.trim().parse().map_err(|_| Error::bad_input(format!("--param {k}"), format!("{v:?} is not a number")))?;
        rig.validate_override(k.trim(), v)?;
        out.insert(k.trim().to_string(), v);
    }
    Ok(out)
}

enum Output {
    Png(PathBuf),
    Sequence(PathBuf),
    Mp4(PathBuf),
}

fn classify(out: &Path) -> Result<Output, Error> {
    let s = out.to_string_lossy();
    let ext = out.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
    if s.ends_with('/') || out.is_dir() {
        Ok(Output::Sequence(out.to_path_buf()))
    } else if ext.as_deref() == Some("png") {
        Ok(Output::Png(out.to_path_buf()))
    } else if ext.as_deref() == Some("mp4") {
        Ok(Output::Mp4(out.to_path_buf()))
    } else {
        Err(Error::bad_input("--out", format!("{s:?}: use frame.png, DIR/ (PNG sequence) or video.mp4")))
    }
}

/// `--frame FILE`: one PNG of a given, already-resolved frame (the browser test compares the
/// page's pixels with this).
fn render_given_frame(path: &Path, args: &RenderArgs) -> anyhow::Result<()> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::user_file(path, e))?;
    let frame: ParamFrame = serde_json::from_str(&text).map_err(|e| Error::bad_input(path.display().to_string(), format!("not a ParamFrame: {e}")))?;
    let scene = if frame.scene.is_empty() { args.scene.clone() } else { frame.scene.clone() };
    let def = catalog().require(&scene)?;
    let (w, h) = parse_size(&args.size, "--size", MAX_SIZE, MAX_SIZE)?;
    let out = args.out.as_deref().ok_or_else(|| Error::bad_input("--out", "--frame needs --out frame.png"))?;
    let Output::Png(out) = classify(out)? else {
        return Err(Error::bad_input("--out", "--frame renders one PNG").into());
    };
    let opts = render_options(args)?;
    let (device, queue) = gpu::headless_device()?;
    let img = Renderer::new(device, queue).render(&def.name, &frame, w, h, &opts)?;
    png::write_png(&out, w, h, &img.rgba)?;
    eprintln!("wrote {} ({w}x{h}, scene {}, t = {:.3} s)", out.display(), def.name, frame.time);
    Ok(())
}

/// The options of `--quality`, `--aa` and `--no-cone`.
pub fn render_options(args: &RenderArgs) -> Result<RenderOptions, Error> {
    let names = || raybeat_render::LEVELS.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", ");
    let level = RenderOptions::level(&args.quality).ok_or_else(|| Error::bad_input("--quality", format!("{:?}: one of {}", args.quality, names())))?;
    let aa = args.aa.unwrap_or(level.aa);
    if aa == 0 || aa > 64 {
        return Err(Error::bad_input("--aa", "samples per pixel must be 1..=64"));
    }
    Ok(RenderOptions { cone: !args.no_cone, aa, ..level })
}

/// `--time`, checked; `default` when not given.
pub fn time_arg(time: Option<f64>, default: f64) -> Result<f64, Error> {
    match time {
        None => Ok(default),
        Some(t) if t.is_finite() && t >= 0.0 => Ok(t),
        Some(_) => Err(Error::bad_input("--time", "must be a finite time >= 0 seconds")),
    }
}

pub fn run(args: RenderArgs) -> anyhow::Result<()> {
    if let Some(path) = &args.frame {
        return render_given_frame(path, &args);
    }
    if let Some(sheet) = &args.sheet {
        return super::render_sheet::run(sheet, &args);
    }
    let def = catalog().require(&args.scene)?;
    let (w, h) = parse_size(&args.size, "--size", MAX_SIZE, MAX_SIZE)?;
    let out = args.out.clone().ok_or_else(|| Error::bad_input("--out", "give --out FILE (or --sheet FILE)"))?;
    let output = classify(&out)?;
    let time = time_arg(args.time, 0.0)?;
    if args.fps == 0 || args.fps > 240 {
        return Err(Error::bad_input("--fps", "must be 1..=240").into());
    }
    let mut rig = Rig::for_scene(def);
    let overrides = parse_overrides(&args.params, &rig)?;
    if matches!(output, Output::Mp4(_)) {
        video::check_ffmpeg()?;
    }
    let song = load_song(args.song.as_deref(), args.demo)?;
    let opts = render_options(&args)?;
    let (device, queue) = gpu::headless_device()?;
    let mut renderer = Renderer::new(device, queue);
    let frame_at = |t: f64| song.as_ref().map(|s| s.frame_at(t)).unwrap_or_else(|| ParamFrame::silent(t));

    if let Output::Png(path) = &output {
        let f = settled_frame(&mut rig, frame_at, time, &overrides);
        let img = renderer.render(&def.name, &f, w, h, &opts)?;
        png::write_png(path, w, h, &img.rgba)?;
        eprintln!("wrote {} ({w}x{h}, scene {}, t = {:.3} s)", path.display(), def.name, time);
        return Ok(());
    }

    let total = match (&song, args.duration) {
        (_, Some(d)) if d.is_finite() && d > 0.0 => d,
        (_, Some(_)) => return Err(Error::bad_input("--duration", "must be > 0 seconds").into()),
        (Some(s), None) => (s.duration() - args.start).max(0.0),
        (None, None) => return Err(Error::bad_input("--song", "a sequence or video needs --song FILE, --demo or --duration").into()),
    };
    let n = (total * args.fps as f64).round().max(1.0) as u64;
    let bar = ProgressBar::new(n);
    bar.set_style(ProgressStyle::with_template("{msg} {bar:40} {pos}/{len} frames, {per_sec}, {eta} left").expect("static template"));
    bar.set_message(format!("rendering {}", def.name));

    let tmp_wav = std::env::temp_dir().join(format!("raybeat-audio-{}.wav", std::process::id()));
    let mut sink = match &output {
        Output::Sequence(dir) => {
            std::fs::create_dir_all(dir).map_err(|e| Error::user_file(dir, e))?;
            None
        }
        Output::Mp4(path) => {
            // The clip's own interval of the song: its first frame shows --start.
            let audio = match &song {
                Some(s) => {
                    std::fs::write(&tmp_wav, &s.wav).map_err(|e| Error::io(&tmp_wav, e))?;
                    Some((tmp_wav.as_path(), args.start))
                }
                None => None,
            };
            Some(video::FfmpegWriter::start(path, w, h, args.fps, audio)?)
        }
        Output::Png(_) => unreachable!("handled above"),
    };
    for i in 0..n {
        let t = args.start + i as f64 / args.fps as f64;
        let mut f = frame_at(t);
        rig.resolve(&mut f, &overrides);
        let img = renderer.render(&def.name, &f, w, h, &opts).with_context(|| format!("frame {i} (t = {t:.3} s)"))?;
        match (&output, sink.as_mut()) {
            (Output::Sequence(dir), _) => png::write_png(&dir.join(format!("frame_{i:06}.png")), w, h, &img.rgba)?,
            (_, Some(writer)) => writer.write_frame(&img.rgba)?,
            _ => unreachable!("sink exists for video"),
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    if let Some(writer) = sink {
        let r = writer.finish();
        let _ = std::fs::remove_file(&tmp_wav);
        r?;
    }
    eprintln!("wrote {} frames of {} at {w}x{h}, {} fps to {}", n, def.name, args.fps, out.display());
    Ok(())
}
