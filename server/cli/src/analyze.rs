//! `raybeat analyze FILE|--demo`: analyse a song offline and print a summary or JSON.

use anyhow::Context;
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use raybeat_lab::midi_truth::midi_truth;
use raybeat_lab::score;
use raybeat_core::audio::{run_analyzer, decode_file, demo_song, AnalyzerConfig, DecodedAudio};
use raybeat_core::pipeline::frames_with_mood;
use std::io::{IsTerminal, Write};
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct AnalyzeArgs {
    /// Audio file (WAV, FLAC, MP3, OGG Vorbis, ...); omit with --demo
    #[arg(required_unless_present = "demo", conflicts_with = "demo")]
    pub file: Option<PathBuf>,
    /// Analyse the built-in synthesised demo song instead of a file
    #[arg(long)]
    pub demo: bool,
    /// Frames per second of song time
    #[arg(long, default_value_t = 60.0)]
    pub fps: f32,
    /// Lock the tempo to this BPM instead of estimating it (the phase is still tracked)
    #[arg(long)]
    pub lock_bpm: Option<f32>,
    /// Print one JSON object (duration_s, sample_rate, channels, tempo_bpm, confidence, beats, onsets, ...)
    #[arg(long)]
    pub json: bool,
    /// Write every frame as one JSON object per line to this file: the frames the server
    /// streams, with the mood and visual configuration filled in (slower than the plain analysis)
    #[arg(long, value_name = "OUT.jsonl")]
    pub frames: Option<PathBuf>,
    /// Score the result against this MIDI file's beats and note onsets (for songs rendered
    /// from MIDI); adds "truth" and "scores" to --json and a score line to the summary
    #[arg(long, value_name = "SONG.mid")]
    pub truth_midi: Option<PathBuf>,
    /// Analyzer settings as JSON (any subset of the fields of `AnalyzerConfig`, see
    /// docs/analysis.md; missing fields keep their defaults). --fps and --lock-bpm win.
    #[arg(long, value_name = "CONFIG.json")]
    pub config: Option<PathBuf>,
}

/// Reads `--config`: a missing file or a bad field is bad input naming the file.
pub fn read_config(path: &std::path::Path) -> raybeat_core::Result<AnalyzerConfig> {
    let what = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| raybeat_core::Error::bad_input(what.clone(), e.to_string()))?;
    serde_json::from_str(&text).map_err(|e| raybeat_core::Error::bad_input(what, format!("not an analyzer config: {e}")))
}

pub fn run(args: AnalyzeArgs) -> anyhow::Result<()> {
    let (audio, name): (DecodedAudio, String) = match &args.file {
        Some(p) => (decode_file(p)?, p.display().to_string()),
        None => (demo_song().audio.clone(), "demo song".into()),
    };
    let base = match &args.config {
        Some(p) => read_config(p)?,
        None => AnalyzerConfig::default(),
    };
    let cfg = AnalyzerConfig { fps: args.fps, lock_bpm: args.lock_bpm.or(base.lock_bpm), ..base };
    cfg.validate()?;
    // The bar only draws on a terminal: piped or captured stderr stays clean.
    let bar = if std::io::stderr().is_terminal() && audio.duration_s() > 20.0 {
        let b = ProgressBar::with_draw_target(Some(1000), ProgressDrawTarget::stderr());
        b.set_style(ProgressStyle::with_template("analysing {bar:40} {percent}%").unwrap_or(ProgressStyle::default_bar()));
        b
    } else {
        ProgressBar::hidden()
    };
    let mut progress = |p: f32| bar.set_position((p * 1000.0) as u64);
    // The mood tracker only changes the frames' mood fields, so the summary (beats, onsets,
    // tempo) is the same either way; it runs only when the frames are written.
    let song = if args.frames.is_some() { frames_with_mood(&audio, &cfg, &mut progress)? } else { run_analyzer(&audio, &cfg, &mut progress)? };
    bar.finish_and_clear();
    if let Some(path) = &args.frames {
        let f = std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?;
        let mut w = std::io::BufWriter::new(f);
        for fr in &song.frames {
            serde_json::to_writer(&mut w, fr)?;
            w.write_all(b"\n")?;
        }
        w.flush()?;
    }
    let truth = match &args.truth_midi {
        Some(p) => {
            let bytes = std::fs::read(p).map_err(|e| raybeat_core::Error::bad_input(p.display().to_string(), e.to_string()))?;
            Some(midi_truth(&bytes, 0.03).map_err(|e| match e {
                raybeat_core::Error::BadInput { reason, .. } => raybeat_core::Error::bad_input(p.display().to_string(), reason),
                other => other,
            })?)
        }
        None => None,
    };
    let scores = truth.as_ref().map(|t| {
        let c = score::continuity(&t.beats, &song.beats);
        let o = score::onset_f(&t.onsets, &song.onsets);
        serde_json::json!({
            "beat_f": score::beat_f(&t.beats, &song.beats),
            "cml_c": c.cml_c,
            "cml_t": c.cml_t,
            "aml_t": c.aml_t,
            "downbeat_f": score::beat_f(&t.downbeats, &song.downbeats),
            "onset_f": o.f_measure,
            "onset_precision": o.precision,
            "onset_recall": o.recall,
        })
    });
    if args.json {
        let mut v = serde_json::json!({
            "file": name,
            "duration_s": song.duration_s,
            "sample_rate": song.sample_rate,
            "channels": song.channels,
            "fps": cfg.fps,
            "frames": song.frames.len(),
            "tempo_bpm": song.tempo_bpm,
            "confidence": song.confidence,
            "latency_s": raybeat_core::audio::Analyzer::new(song.sample_rate, song.channels, cfg.clone())?.latency_s(),
            "beats": song.beats,
            "downbeats": song.downbeats,
            "onsets": song.onsets,
        });
        if let (Some(t), Some(sc)) = (&truth, &scores) {
            v["truth"] = serde_json::json!({ "beats": t.beats, "downbeats": t.downbeats, "onsets": t.onsets, "tempi": t.tempi });
            v["scores"] = sc.clone();
        }
        // A closed pipe (`| head`) is not an error worth a panic.
        let mut out = std::io::stdout().lock();
        if let Err(e) = writeln!(out, "{v}") {
            if e.kind() != std::io::ErrorKind::BrokenPipe {
                return Err(e.into());
            }
        }
    } else {
        println!("{name}");
        println!("  duration     {:.2} s", song.duration_s);
        println!("  sample rate  {} Hz, {} channel(s)", song.sample_rate, song.channels);
        println!("  frames       {} at {} fps", song.frames.len(), cfg.fps);
        println!("  tempo        {:.1} BPM (confidence {:.2}){}", song.tempo_bpm, song.confidence,
            if cfg.lock_bpm.is_some() { " locked" } else { "" });
        println!("  beats        {} ({} at a bar start)", song.beats.len(), song.downbeats.len());
        println!("  onsets       {}", song.onsets.len());
        if let Some(sc) = &scores {
            let g = |k: &str| sc[k].as_f64().unwrap_or(0.0);
            println!(
                "  vs MIDI      beat F {:.3}, CMLt {:.3}, AMLt {:.3}, downbeat F {:.3}, onset F {:.3}",
                g("beat_f"),
                g("cml_t"),
                g("aml_t"),
                g("downbeat_f"),
                g("onset_f")
            );
        }
    }
    Ok(())
}
