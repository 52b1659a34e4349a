//! `raybeat render --sheet out.png`: every scene (rows) under every mood configuration
//! (columns) at one song time, labelled, with each tile's colour statistics printed (the
//! targets of docs/looks.md: luma span >= 40%, weakest channel >= 25% of the strongest,
//! colourfulness >= 15). The song's frame at that time is used as it is except for its
//! visual configuration, which each column sets in full (no blend).

use raybeat_core::mood::configs::{config_name, configuration, CONFIG_COUNT};
use raybeat_core::rig::Rig;
use raybeat_core::scene::catalog;
use raybeat_core::size::parse_size;
use raybeat_core::ParamFrame;
use raybeat_lab::render::looks::Looks;
use raybeat_render::sheet::{compose, Tile};
use raybeat_render::{gpu, png, Renderer, MAX_SIZE};
use std::collections::BTreeMap;
use std::path::Path;

use super::render::{time_arg, RenderArgs};
use super::song_frames::{load_song, settled_frame};

/// Song time of the sheet's frames when --time is not given: ten seconds in, past the
/// analysis warm-up and inside the music.
const SHEET_TIME_S: f64 = 10.0;

pub fn run(out: &Path, args: &RenderArgs) -> anyhow::Result<()> {
    let (tw, th) = parse_size(&args.tile, "--tile", MAX_SIZE, MAX_SIZE)?;
    let time = time_arg(args.time, SHEET_TIME_S)?;
    let song = load_song(args.song.as_deref(), args.demo)?;
    let (device, queue) = gpu::headless_device()?;
    let mut renderer = Renderer::new(device, queue);
    let opts = super::render::render_options(args)?;
    let base = |t: f64| song.as_ref().map(|s| s.frame_at(t)).unwrap_or_else(|| ParamFrame::silent(t));
    let mut tiles = Vec::new();
    let mut failing = 0;
    println!("| scene | configuration | luma p1-p99 | weakest channel | colourfulness | meets targets |");
    println!("|---|---|---:|---:|---:|---|");
    for def in &catalog().scenes {
        for id in 0..CONFIG_COUNT {
            let mut rig = Rig::for_scene(def);
            let with_config = |t: f64| {
                let mut f = base(t);
                f.visual = configuration(id);
                f.mood.config_id = id;
                f.mood.blend = 1.0;
                f
            };
            let frame = settled_frame(&mut rig, with_config, time, &BTreeMap::new());
            let img = renderer.render(&def.name, &frame, tw, th, &opts)?;
            let looks = Looks::of(&img.rgba);
            let missed = looks.shortfalls();
            failing += usize::from(!missed.is_empty());
            println!(
                "| {} | {} | {:.0}% | {:.0}% | {:.1} | {} |",
                def.name,
                config_name(id),
                100.0 * looks.luma_span(),
                100.0 * looks.channel_balance(),
                looks.colourfulness,
                if missed.is_empty() { "yes".to_string() } else { missed.join("; ") }
            );
            tiles.push(Tile { rgba: img.rgba, label: format!("{} {}", def.name, config_name(id)) });
        }
    }
    let (w, h, rgba) = compose(&tiles, CONFIG_COUNT as u32, tw, th);
    png::write_png(out, w, h, &rgba)?;
    eprintln!("wrote {} ({w}x{h}: {} scenes x {CONFIG_COUNT} configurations at {tw}x{th}, t = {time:.1} s); {failing} tile(s) miss a target", out.display(), catalog().scenes.len());
    Ok(())
}
