//! `raybeat mood`: the mood of a file or the demo song, and the model's tools
//! (train, features of the rendered data set, evaluation table).

use clap::{Args, Subcommand};
use raybeat_lab::mood::eval::evaluate;
use raybeat_core::mood::mlp::{argmax, Mlp, TrainConfig};
use raybeat_core::mood::model::ModelFile;
use raybeat_core::mood::SongMood;
use raybeat_lab::mood::{corpus, dataset};
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
#[command(args_conflicts_with_subcommands = true)]
pub struct MoodArgs {
    #[command(subcommand)]
    pub action: Option<MoodAction>,
    /// Audio file to analyse (any format the decoder reads).
    pub file: Option<PathBuf>,
    /// Analyse the built-in demo song instead of a file.
    #[arg(long, conflicts_with = "file")]
    pub demo: bool,
    /// Print the full result as JSON.
    #[arg(long)]
    pub json: bool,
    /// Use this model file instead of the shipped one.
    #[arg(long)]
    pub model: Option<PathBuf>,
}

#[derive(Subcommand, Debug)]
pub enum MoodAction {
    /// Train the 2-10-3 MLP on a CSV with columns energy,valence,label (rows marked
    /// split=test, if any, are held out and scored).
    Train {
        data: PathBuf,
        #[arg(long, default_value = "model.json")]
        out: PathBuf,
        #[arg(long, default_value_t = TrainConfig::default().seed)]
        seed: u64,
        #[arg(long, default_value_t = TrainConfig::default().epochs)]
        epochs: usize,
    },
    /// Fit the energy and valence calibrations on the training rows of features.csv (its
    /// energy_raw and valence_raw columns) and print them as affect.rs states them.
    Calibrate { features: PathBuf },
    /// Audio features of the rendered data set: renders.csv -> features.csv.
    Features {
        renders: PathBuf,
        #[arg(long)]
        out: PathBuf,
    },
    /// Compare tempo and key methods on the TRAINING renderings only (rows with
    /// split=test are skipped before their audio is read).
    Variants { renders: PathBuf },
    /// Accuracy of the MLP and the simpler models on held-out pieces, and the key score.
    Eval {
        features: PathBuf,
        #[arg(long, default_value_t = TrainConfig::default().epochs)]
        epochs: usize,
        #[arg(long, default_value_t = TrainConfig::default().learning_rate)]
        learning_rate: f32,
    },
}

pub fn run(args: MoodArgs) -> anyhow::Result<()> {
    match args.action {
        Some(MoodAction::Train { data, out, seed, epochs }) => train(&data, &out, TrainConfig { seed, epochs, ..TrainConfig::default() }),
        Some(MoodAction::Features { renders, out }) => features(&renders, &out),
        Some(MoodAction::Calibrate { features }) => {
            let text = std::fs::read_to_string(&features).map_err(|e| raybeat_core::Error::user_file(&features, e))?;
            let (e, v) = raybeat_lab::mood::calibrate::fit_table(&text, &features.display().to_string())?;
            println!("pub const ENERGY_CALIBRATION: Calibration = Calibration {{ scale: {:.3}, center: {:.4} }};", e.scale, e.center);
            println!("pub const VALENCE_CALIBRATION: Calibration = Calibration {{ scale: {:.3}, center: {:.4} }};", v.scale, v.center);
            Ok(())
        }
        Some(MoodAction::Variants { renders }) => variants(&renders),
        Some(MoodAction::Eval { features, epochs, learning_rate }) => {
            let cfg = TrainConfig { epochs, learning_rate, ..TrainConfig::default() };
            let text = std::fs::read_to_string(&features).map_err(|e| raybeat_core::Error::user_file(&features, e))?;
            let report = evaluate(&text, &features.display().to_string(), &cfg)?;
            print!("{}", report.markdown());
            Ok(())
        }
        None => analyze(&args),
    }
}

fn train(data: &Path, out: &Path, cfg: TrainConfig) -> anyhow::Result<()> {
    let samples = dataset::read_csv(data)?;
    let train: Vec<_> = dataset::training_rows(&samples).iter().map(|s| (s.x, s.class.index())).collect();
    let test: Vec<_> = dataset::test_rows(&samples).iter().map(|s| (s.x, s.class.index())).collect();
    let mlp = Mlp::train(&train, &cfg);
    let acc = |d: &[([f32; 2], usize)]| d.iter().filter(|(x, y)| argmax(&mlp.probs(*x)) == *y).count() as f32 / d.len().max(1) as f32;
    println!("trained on {} rows: loss {:.4}, accuracy {:.1}%", train.len(), mlp.loss(&train), 100.0 * acc(&train));
    if !test.is_empty() {
        println!("held out {} rows: accuracy {:.1}%", test.len(), 100.0 * acc(&test));
    }
    ModelFile::new(mlp, cfg, train.len(), &data.display().to_string()).save(out)?;
    println!("wrote {}", out.display());
    Ok(())
}

fn features(renders: &Path, out: &Path) -> anyhow::Result<()> {
    // Paths in renders.csv are relative to the repository root (the current directory).
    let text = corpus::features_table(renders, Path::new("."), |i, n| {
        if i % 25 == 0 || i == n {
            eprintln!("features {i}/{n}");
        }
    })?;
    std::fs::write(out, text).map_err(|e| raybeat_core::Error::user_file(out, e))?;
    println!("wrote {}", out.display());
    Ok(())
}

fn variants(renders: &Path) -> anyhow::Result<()> {
    let data = raybeat_lab::mood::variants::load_training(renders, Path::new("."), |i, n| {
        if i % 50 == 0 || i == n {
            eprintln!("training renderings {i}/{n}");
        }
    })?;
    println!("{}", raybeat_lab::mood::variants::tempo_table(&data));
    println!("{}", raybeat_lab::mood::variants::key_table(&data));
    println!("Learned profiles from all training chorale renderings (plain sum), as shipped in key.rs:\n");
    print!("{}", raybeat_lab::mood::variants::learned_profiles_text(&data));
    Ok(())
}

fn analyze(args: &MoodArgs) -> anyhow::Result<()> {
    let model = match &args.model {
        Some(p) => ModelFile::load(p)?,
        None => ModelFile::shipped(),
    };
    let decoded;
    let audio = if args.demo {
        &raybeat_core::audio::demo::demo_song().audio
    } else if let Some(path) = &args.file {
        decoded = raybeat_core::audio::decode::decode_file(path)?;
        &decoded
    } else {
        anyhow::bail!(raybeat_core::Error::bad_input("mood", "give an audio FILE or --demo (or a subcommand: train, features, eval)"));
    };
    let m = raybeat_core::mood::song::mood_of_mono_with(&audio.mono(), audio.sample_rate, &model.weights)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&m)?);
    } else {
        print_song(&m);
    }
    Ok(())
}

/// Human-readable summary of a song's mood.
pub fn print_song(m: &SongMood) {
    println!("mood     {}  (happy {:.2}, sad {:.2}, angry {:.2})", m.label, m.probs[0], m.probs[1], m.probs[2]);
    println!("energy   {:.2}   valence {:.2}   configuration {}", m.energy, m.valence, m.config_id);
    println!("key      {} (confidence {:.2})   tempo {:.0} BPM", m.key, m.key_confidence, m.features.tempo_bpm);
    println!("timeline");
    for s in &m.timeline {
        println!(
            "  {:6.1}-{:6.1} s  {:5}  energy {:.2}  valence {:.2}  {:3.0} BPM  {}  config {}",
            s.start_s, s.end_s, s.label, s.energy, s.valence, s.tempo_bpm, s.key, s.config_id
        );
    }
}
