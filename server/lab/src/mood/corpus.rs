//! The rendered data set: from `data/mood/renders.csv` (written by
//! scripts/mood/make_dataset.py) to `data/mood/features.csv` (one row of audio features,
//! energy, valence, label and reference key per rendering).

use raybeat_core::mood::affect::{energy, energy_raw, valence, valence_raw};
use raybeat_core::mood::features::Features;
use raybeat_core::mood::song::features_of;
use raybeat_core::{Error, Result};
use std::path::Path;

/// Sample rate of the renderings (fluidsynth -r 44100), raw signed 16-bit stereo.
pub const RENDER_SAMPLE_RATE: u32 = 44100;

/// A header-indexed comma-separated table (no quoting: none of our fields hold commas).
pub struct Table {
    pub header: Vec<String>,
    pub rows: Vec<(usize, Vec<String>)>,
    what: String,
}

impl Table {
    pub fn parse(text: &str, what: &str) -> Result<Table> {
        let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
        let (_, header) = lines.next().ok_or_else(|| Error::bad_input(what, "empty file"))?;
        let header: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
        let rows = lines.map(|(i, l)| (i + 1, l.split(',').map(|s| s.trim().to_string()).collect())).collect();
        Ok(Table { header, rows, what: what.into() })
    }

    pub fn read(path: &Path) -> Result<Table> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::user_file(path, e))?;
        Table::parse(&text, &path.display().to_string())
    }

    pub fn column(&self, name: &str) -> Result<usize> {
        self.header.iter().position(|h| h == name).ok_or_else(|| Error::bad_input(&self.what, format!("line 1: no `{name}` column")))
    }

    /// Field `col` of the row at `line`.
    pub fn field<'a>(&self, row: &'a [String], line: usize, col: usize) -> Result<&'a str> {
        row.get(col).map(|s| s.as_str()).ok_or_else(|| Error::bad_input(&self.what, format!("line {line}: missing `{}` column", self.header[col])))
    }

    pub fn number(&self, row: &[String], line: usize, col: usize) -> Result<f32> {
        let s = self.field(row, line, col)?;
        match s.parse::<f32>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(Error::bad_input(&self.what, format!("line {line}: `{}` is not a finite number: {s:?}", self.header[col]))),
        }
    }
}

/// Read raw interleaved signed 16-bit little-endian stereo and mix it to mono.
pub fn read_raw_s16_stereo(path: &Path) -> Result<Vec<f32>> {
    let bytes = std::fs::read(path).map_err(|e| Error::user_file(path, e))?;
    if bytes.len() % 4 != 0 {
        return Err(Error::bad_input(path.display().to_string(), "raw s16 stereo file length is not a multiple of 4 bytes"));
    }
    Ok(bytes
        .chunks_exact(4)
        .map(|c| {
            let l = i16::from_le_bytes([c[0], c[1]]) as f32;
            let r = i16::from_le_bytes([c[2], c[3]]) as f32;
            (l + r) / (2.0 * 32768.0)
        })
        .collect())
}

pub const FEATURE_HEADER: &str = "piece,split,label,energy,valence,key_ref,key_known,key_est,key_confidence,mode_margin,\
loudness_db,dynamic_range_db,onset_rate,centroid_hz,rolloff_hz,flux,tempo_bpm,tempo_confidence,percussiveness,bpm_ref,\
roughness,energy_raw,valence_raw";

/// One output row for a rendering's features.
pub fn feature_row(piece: &str, split: &str, label: &str, key_ref: &str, key_known: &str, bpm_ref: &str, f: &Features) -> String {
    let (key_est, conf, margin) = match f.key {
        Some(k) => (k.key.name(), k.confidence, k.mode_margin),
        None => ("unknown".to_string(), 0.0, 0.0),
    };
    format!(
        "{piece},{split},{label},{:.4},{:.4},{key_ref},{key_known},{key_est},{conf:.4},{margin:.4},{:.2},{:.2},{:.3},{:.1},{:.1},{:.3},{:.1},{:.3},{:.4},{bpm_ref},{:.5},{:.5},{:.5}",
        energy(f),
        valence(f),
        f.loudness_db,
        f.dynamic_range_db,
        f.onset_rate,
        f.centroid_hz,
        f.rolloff_hz,
        f.flux,
        f.tempo_bpm,
        f.tempo_confidence,
        f.percussiveness,
        f.roughness,
        energy_raw(f),
        valence_raw(f),
    )
}

/// Compute features.csv text from renders.csv; paths in `file` are relative to `root`.
pub fn features_table(renders: &Path, root: &Path, mut progress: impl FnMut(usize, usize)) -> Result<String> {
    let t = Table::read(renders)?;
    let [file, piece, split, label, key, known, bpm] = ["file", "piece", "split", "label", "key", "key_known", "bpm"].map(|c| t.column(c));
    let (file, piece, split, label, key, known, bpm) = (file?, piece?, split?, label?, key?, known?, bpm?);
    let mut out = String::from(FEATURE_HEADER);
    out.push('\n');
    for (i, (line, row)) in t.rows.iter().enumerate() {
        let path = root.join(t.field(row, *line, file)?);
        let mono = read_raw_s16_stereo(&path)?;
        let f = features_of(&mono, RENDER_SAMPLE_RATE)?;
        let get = |c| t.field(row, *line, c);
        out.push_str(&feature_row(get(piece)?, get(split)?, get(label)?, get(key)?, get(known)?, get(bpm)?, &f));
        out.push('\n');
        progress(i + 1, t.rows.len());
    }
    Ok(out)
}
