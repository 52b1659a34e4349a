//! `raybeat bench analysis`: real-time factor of the full analysis on one thread for a
//! 3-minute song, with decoding timed apart, and `aubio onset` / `aubio tempo` on the same
//! file in the same run. Prints medians over `--runs` repetitions.

use anyhow::Context;
use clap::Args;
use raybeat_core::audio::decode::{encode_wav, WavFormat};
use raybeat_core::audio::{run_analyzer, decode_file, demo_song, AnalyzerConfig, DecodedAudio};
use std::path::PathBuf;
use std::process::Command;
use std::time::Instant;

use crate::stats::median;

#[derive(Args, Debug)]
pub struct BenchAnalysisArgs {
    /// Audio file to benchmark; default: the demo song tiled to --seconds, written as 16-bit WAV
    pub file: Option<PathBuf>,
    /// Length of the generated song in seconds
    #[arg(long, default_value_t = 180.0)]
    pub seconds: f64,
    /// Repetitions; medians are reported
    #[arg(long, default_value_t = 5)]
    pub runs: usize,
    /// Skip the aubio comparison
    #[arg(long)]
    pub no_aubio: bool,
}


fn tiled_demo(seconds: f64) -> DecodedAudio {
    let d = &demo_song().audio;
    let want = (seconds * d.sample_rate as f64) as usize * d.channels as usize;
    let interleaved = d.interleaved.iter().copied().cycle().take(want).collect();
    DecodedAudio { sample_rate: d.sample_rate, channels: d.channels, interleaved }
}

fn time_aubio(sub: &str, file: &std::path::Path) -> Option<f64> {
    let t = Instant::now();
    let out = Command::new("aubio").arg(sub).arg("-i").arg(file).output().ok()?;
    let dt = t.elapsed().as_secs_f64();
    out.status.success().then_some(dt)
}

pub fn run(args: BenchAnalysisArgs) -> anyhow::Result<()> {
    let generated = args.file.is_none();
    let path = match &args.file {
        Some(p) => p.clone(),
        None => {
            let p = std::env::temp_dir().join(format!("raybeat-bench-{}.wav", std::process::id()));
            std::fs::write(&p, encode_wav(&tiled_demo(args.seconds), WavFormat::Int16))
                .with_context(|| format!("writing {}", p.display()))?;
            p
        }
    };
    let result = bench(&args, &path);
    if generated {
        let _ = std::fs::remove_file(&path);
    }
    result
}

fn bench(args: &BenchAnalysisArgs, path: &std::path::Path) -> anyhow::Result<()> {
    let runs = args.runs.max(1);
    let mut decode_t = Vec::new();
    let mut audio = None;
    for _ in 0..runs {
        let t = Instant::now();
        let a = decode_file(path)?;
        decode_t.push(t.elapsed().as_secs_f64());
        audio = Some(a);
    }
    let audio = audio.context("no run")?;
    let dur = audio.duration_s();
    let cfg = AnalyzerConfig::default();
    let mut analyse_t = Vec::new();
    let mut frames = 0;
    for _ in 0..runs {
        let t = Instant::now();
        let s = run_analyzer(&audio, &cfg, &mut |_| {})?;
        analyse_t.push(t.elapsed().as_secs_f64());
        frames = s.frames.len();
    }
    let (dec, ana) = (median(decode_t), median(analyse_t));
    println!("file: {} ({dur:.1} s, {} Hz, {} ch), {runs} runs, medians, one thread", path.display(), audio.sample_rate, audio.channels);
    println!("| step | median s | x real time | analysis speed-up |");
    println!("|---|---:|---:|---:|");
    println!("| raybeat decode (symphonia) | {dec:.4} | {:.0} | |", dur / dec);
    println!("| raybeat analysis ({frames} frames, all features) | {ana:.4} | {:.0} | 1.0 |", dur / ana);
    if !args.no_aubio {
        for sub in ["onset", "tempo"] {
            let ts: Vec<f64> = (0..runs).filter_map(|_| time_aubio(sub, path)).collect();
            if ts.is_empty() {
                println!("| aubio {sub} | not available (install aubio-tools) | | |");
                continue;
            }
            let m = median(ts);
            println!("| aubio {sub} (decode included, hop 256) | {m:.4} | {:.0} | {:.2} |", dur / m, m / ana);
        }
        println!("(speed-up = aubio time / raybeat analysis time; aubio's includes its own decoding,");
        println!(" raybeat's decode+analysis together: {:.0}x real time)", dur / (dec + ana));
    }
    Ok(())
}
