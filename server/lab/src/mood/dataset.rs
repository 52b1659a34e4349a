//! Labelled (energy, valence) data from CSV: the source's shape, `energy,valence,label`.
//!
//! The header names the columns (any order; other columns are ignored). A `split` column,
//! when present, marks rows `train` or `test` (the committed data set is split by piece).
//! Every bad row is an error naming its line: a missing column, a number that does not
//! parse or is not finite, a value outside 0..1, or an unknown label.

use raybeat_core::mood::mlp::{Class, CLASSES};
use raybeat_core::{Error, Result};
use std::path::Path;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Split {
    Train,
    Test,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    pub x: [f32; 2],
    pub class: Class,
    /// `None` when the file has no `split` column.
    pub split: Option<Split>,
}

/// Parse CSV text; `what` names the source in errors (usually the path).
pub fn parse_csv(text: &str, what: &str) -> Result<Vec<Sample>> {
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
    let (_, header) = lines.next().ok_or_else(|| Error::bad_input(what, "empty file: expected a header energy,valence,label"))?;
    let cols: Vec<&str> = header.split(',').map(|c| c.trim()).collect();
    let find = |name: &str| cols.iter().position(|c| c.eq_ignore_ascii_case(name));
    let need = |name: &str| find(name).ok_or_else(|| Error::bad_input(what, format!("line 1: header has no `{name}` column (need energy,valence,label)")));
    let (ie, iv, il) = (need("energy")?, need("valence")?, need("label")?);
    let is = find("split");
    let mut out = Vec::new();
    for (i, line) in lines {
        let n = i + 1;
        let fields: Vec<&str> = line.split(',').map(|f| f.trim()).collect();
        let get = |idx: usize, name: &str| {
            fields.get(idx).copied().filter(|f| !f.is_empty()).ok_or_else(|| Error::bad_input(what, format!("line {n}: missing `{name}` column")))
        };
        let num = |idx: usize, name: &str| -> Result<f32> {
            let s = get(idx, name)?;
            let v: f32 = s.parse().map_err(|_| Error::bad_input(what, format!("line {n}: `{name}` is not a number: {s:?}")))?;
            if !v.is_finite() {
                return Err(Error::bad_input(what, format!("line {n}: `{name}` is not finite: {s:?}")));
            }
            if !(0.0..=1.0).contains(&v) {
                return Err(Error::bad_input(what, format!("line {n}: `{name}` = {v} is outside 0..1")));
            }
            Ok(v)
        };
        let energy = num(ie, "energy")?;
        let valence = num(iv, "valence")?;
        let label = get(il, "label")?;
        let class = Class::parse(label).ok_or_else(|| {
            let names: Vec<&str> = CLASSES.iter().map(|c| c.name()).collect();
            Error::bad_input(what, format!("line {n}: unknown label {label:?} (expected one of {})", names.join(", ")))
        })?;
        let split = match is {
            None => None,
            Some(idx) => match get(idx, "split")? {
                s if s.eq_ignore_ascii_case("train") => Some(Split::Train),
                s if s.eq_ignore_ascii_case("test") => Some(Split::Test),
                s => return Err(Error::bad_input(what, format!("line {n}: split must be train or test, not {s:?}"))),
            },
        };
        out.push(Sample { x: [energy, valence], class, split });
    }
    if out.is_empty() {
        return Err(Error::bad_input(what, "no data rows after the header"));
    }
    Ok(out)
}

pub fn read_csv(path: &Path) -> Result<Vec<Sample>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::user_file(path, e))?;
    parse_csv(&text, &path.display().to_string())
}

/// Rows for training: those marked `train`, or all rows when there is no split column.
pub fn training_rows(samples: &[Sample]) -> Vec<Sample> {
    samples.iter().filter(|s| s.split != Some(Split::Test)).copied().collect()
}

/// Held-out rows: those marked `test` (empty when there is no split column).
pub fn test_rows(samples: &[Sample]) -> Vec<Sample> {
    samples.iter().filter(|s| s.split == Some(Split::Test)).copied().collect()
}
