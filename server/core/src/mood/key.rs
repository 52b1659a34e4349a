//! Key and mode from a chromagram: Pearson correlation with the 24 rotations of a pair of
//! key profiles (Krumhansl-Kessler or Temperley); how the frame chromas are summed first
//! ([`KeyMethod`]); the MIREX weighted key score for evaluation.

use serde::{Deserialize, Serialize};

/// Krumhansl & Kessler (1982) probe-tone ratings, C major and C minor.
pub const KK_MAJOR: [f32; 12] = [6.35, 2.23, 3.48, 2.33, 4.38, 4.09, 2.52, 5.19, 2.39, 3.66, 2.29, 2.88];
pub const KK_MINOR: [f32; 12] = [6.33, 2.68, 3.52, 5.38, 2.60, 3.53, 2.54, 4.75, 3.98, 2.69, 3.34, 3.17];

/// Temperley (1999, "What's key for key?") revised profiles, C major and C minor: the
/// leading tone is weighted up and the flat seventh down compared with Krumhansl-Kessler,
/// which separates a key from its dominant (the commonest error here).
pub const TEMPERLEY_MAJOR: [f32; 12] = [5.0, 2.0, 3.5, 2.0, 4.5, 4.0, 2.0, 4.5, 2.0, 3.5, 1.5, 4.0];
pub const TEMPERLEY_MINOR: [f32; 12] = [5.0, 2.0, 3.5, 4.5, 2.0, 4.0, 2.0, 4.5, 3.5, 2.0, 1.5, 4.0];

/// Profiles learned from the training chorale renderings (never the held-out pieces): the
/// mean of each rendering's summed chroma rotated to its score tonic, per mode, scaled to a
/// maximum of 1. Printed by `raybeat mood variants data/mood/renders.csv`. They carry the
/// synthesiser's harmonics (the fifth outweighs the tonic) and the data set's minor (made
/// by lowering the 3rd, 6th and 7th, so the flat seventh outweighs the leading tone).
pub const LEARNED_MAJOR: [f32; 12] = [0.946, 0.106, 0.770, 0.100, 0.880, 0.610, 0.179, 1.000, 0.095, 0.651, 0.121, 0.712];
pub const LEARNED_MINOR: [f32; 12] = [0.964, 0.139, 0.725, 0.728, 0.141, 0.593, 0.182, 1.000, 0.488, 0.213, 0.601, 0.193];

/// A pair of key profiles (C major, C minor), rotated for the other tonics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Profiles {
    pub major: [f32; 12],
    pub minor: [f32; 12],
}

impl Profiles {
    pub const KRUMHANSL_KESSLER: Profiles = Profiles { major: KK_MAJOR, minor: KK_MINOR };
    pub const TEMPERLEY: Profiles = Profiles { major: TEMPERLEY_MAJOR, minor: TEMPERLEY_MINOR };
    pub const LEARNED: Profiles = Profiles { major: LEARNED_MAJOR, minor: LEARNED_MINOR };
}

/// How a run of frame chromas becomes one key: compression of each frame's chroma, equal
/// weight per frame or not, and the profiles. [`KeyMethod::SHIPPED`] is what the features
/// use; `raybeat mood variants` compares the others on the training pieces.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KeyMethod {
    pub profiles: Profiles,
    /// Each frame's chroma c becomes ln(1 + 100 c) (magnitudes: full-scale sine = 1), so a
    /// few loud notes weigh less against the many quieter ones.
    pub log_compress: bool,
    /// Each frame's chroma is scaled to a maximum of 1 before summing (loud and quiet
    /// passages weigh the same).
    pub frame_normalise: bool,
}

impl KeyMethod {
    /// Krumhansl-Kessler on the plain sum of the frame chromas (the method before the
    /// comparison in docs/notes/mood-tried.md).
    pub const PLAIN_KK: KeyMethod = KeyMethod { profiles: Profiles::KRUMHANSL_KESSLER, log_compress: false, frame_normalise: false };

    /// What the features use: the learned profiles on the plain sum, chosen because they
    /// scored best on the training pieces (cross-validated by piece; docs/notes/mood-tried.md).
    pub const SHIPPED: KeyMethod = KeyMethod { profiles: Profiles::LEARNED, ..KeyMethod::PLAIN_KK };

    /// Sum frame chromas into one vector with a maximum of 1 (all zeros for silence).
    pub fn summed_chroma(&self, frames: impl Iterator<Item = [f32; 12]>) -> [f32; 12] {
        let mut sum = [0.0f32; 12];
        for mut c in frames {
            if self.log_compress {
                c.iter_mut().for_each(|v| *v = (1.0 + 100.0 * v.max(0.0)).ln());
            }
            if self.frame_normalise {
                let m = c.iter().cloned().fold(0.0f32, f32::max);
                if m > 1e-9 {
                    c.iter_mut().for_each(|v| *v /= m);
                }
            }
            for (a, b) in sum.iter_mut().zip(c) {
                *a += if b.is_finite() { b } else { 0.0 };
            }
        }
        let max = sum.iter().cloned().fold(0.0f32, f32::max);
        if max > 0.0 {
            sum.iter_mut().for_each(|v| *v /= max);
        }
        sum
    }
}

pub const PITCH_NAMES: [&str; 12] = ["C", "C#", "D", "Eb", "E", "F", "F#", "G", "Ab", "A", "Bb", "B"];

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    Major,
    Minor,
}

/// A key: tonic pitch class (0 = C) and mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Key {
    pub tonic: u8,
    pub mode: Mode,
}

impl Key {
    /// "A minor", "Eb major".
    pub fn name(&self) -> String {
        let m = match self.mode {
            Mode::Major => "major",
            Mode::Minor => "minor",
        };
        format!("{} {}", PITCH_NAMES[self.tonic as usize % 12], m)
    }

    /// The key's place on the Camelot wheel DJ software shows ("8A" = A minor, "8B" = C
    /// major): neighbours on the wheel mix harmonically. The number walks the circle of
    /// fifths from B major / G# minor at 1; A is minor, B major.
    pub fn camelot(&self) -> String {
        let major_tonic = match self.mode {
            Mode::Major => self.tonic as u32,
            Mode::Minor => self.tonic as u32 + 3, // the relative major shares the number
        };
        let n = (major_tonic * 7 % 12 + 7) % 12 + 1;
        format!("{n}{}", if self.mode == Mode::Major { 'B' } else { 'A' })
    }

    /// Parses "A minor", "F# major", "Bb minor" (sharps or flats; case-insensitive mode).
    pub fn parse(s: &str) -> Option<Key> {
        let mut it = s.split_whitespace();
        let (name, mode) = (it.next()?, it.next()?);
        if it.next().is_some() {
            return None;
        }
        let mut chars = name.chars();
        let base = match chars.next()?.to_ascii_uppercase() {
            'C' => 0,
            'D' => 2,
            'E' => 4,
            'F' => 5,
            'G' => 7,
            'A' => 9,
            'B' => 11,
            _ => return None,
        };
        let mut pc: i32 = base;
        for c in chars {
            pc += match c {
                '#' => 1,
                'b' => -1,
                _ => return None,
            };
        }
        let mode = match mode.to_ascii_lowercase().as_str() {
            "major" => Mode::Major,
            "minor" => Mode::Minor,
            _ => return None,
        };
        Some(Key { tonic: pc.rem_euclid(12) as u8, mode })
    }
}

/// The result of matching a chroma vector against the 24 profiles.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct KeyEstimate {
    pub key: Key,
    /// Correlation of the best key, -1..1.
    pub confidence: f32,
    /// Best major correlation minus best minor correlation, -2..2: > 0 leans major.
    pub mode_margin: f32,
}

fn pearson(x: &[f32; 12], y: &[f32; 12]) -> f32 {
    let mx = x.iter().sum::<f32>() / 12.0;
    let my = y.iter().sum::<f32>() / 12.0;
    let (mut num, mut dx, mut dy) = (0.0, 0.0, 0.0);
    for i in 0..12 {
        let (a, b) = (x[i] - mx, y[i] - my);
        num += a * b;
        dx += a * a;
        dy += b * b;
    }
    let den = (dx * dy).sqrt();
    if den > 1e-12 {
        num / den
    } else {
        0.0
    }
}

/// Best of the 24 keys by the Krumhansl-Kessler profiles; `None` when the chroma is flat
/// (silence, noise).
pub fn estimate_key(chroma: &[f32; 12]) -> Option<KeyEstimate> {
    estimate_key_by(chroma, &Profiles::KRUMHANSL_KESSLER)
}

/// Best of the 24 keys by the profiles of `method`.
pub fn estimate_key_with(chroma: &[f32; 12], method: &KeyMethod) -> Option<KeyEstimate> {
    estimate_key_by(chroma, &method.profiles)
}

/// Best of the 24 keys by the given profiles; `None` when the chroma is flat.
pub fn estimate_key_by(chroma: &[f32; 12], profiles: &Profiles) -> Option<KeyEstimate> {
    let max = chroma.iter().cloned().fold(0.0f32, f32::max);
    let min = chroma.iter().cloned().fold(f32::INFINITY, f32::min);
    if !(max > 1e-9) || (max - min) < 1e-6 * max {
        return None;
    }
    let mut best: Option<(f32, Key)> = None;
    let (mut best_major, mut best_minor) = (f32::NEG_INFINITY, f32::NEG_INFINITY);
    for tonic in 0..12u8 {
        for (mode, profile) in [(Mode::Major, &profiles.major), (Mode::Minor, &profiles.minor)] {
            let mut rotated = [0.0f32; 12];
            for (pc, r) in rotated.iter_mut().enumerate() {
                *r = profile[(pc + 12 - tonic as usize) % 12];
            }
            let r = pearson(chroma, &rotated);
            match mode {
                Mode::Major => best_major = best_major.max(r),
                Mode::Minor => best_minor = best_minor.max(r),
            }
            if best.is_none_or(|(b, _)| r > b) {
                best = Some((r, Key { tonic, mode }));
            }
        }
    }
    best.map(|(confidence, key)| KeyEstimate { key, confidence, mode_margin: best_major - best_minor })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn camelot_numbers_match_the_published_wheel() {
        // The wheel as Mixed In Key prints it.
        let wheel = [
            ("C major", "8B"), ("G major", "9B"), ("D major", "10B"), ("A major", "11B"), ("E major", "12B"), ("B major", "1B"),
            ("F# major", "2B"), ("Db major", "3B"), ("Ab major", "4B"), ("Eb major", "5B"), ("Bb major", "6B"), ("F major", "7B"),
            ("A minor", "8A"), ("E minor", "9A"), ("B minor", "10A"), ("F# minor", "11A"), ("C# minor", "12A"), ("G# minor", "1A"),
            ("Eb minor", "2A"), ("Bb minor", "3A"), ("F minor", "4A"), ("C minor", "5A"), ("G minor", "6A"), ("D minor", "7A"),
        ];
        for (name, code) in wheel {
            assert_eq!(Key::parse(name).unwrap().camelot(), code, "{name}");
        }
    }

    #[test]
    fn key_names_round_trip_and_accept_flats() {
        for tonic in 0..12 {
            for mode in [Mode::Major, Mode::Minor] {
                let k = Key { tonic, mode };
                assert_eq!(Key::parse(&k.name()), Some(k));
            }
        }
        assert_eq!(Key::parse("A# minor"), Key::parse("Bb minor"));
        assert_eq!(Key::parse("H major"), None);
        assert_eq!(Key::parse("C lydian"), None);
    }

    #[test]
    fn the_rotated_profile_is_found_as_its_own_key() {
        for tonic in 0..12u8 {
            for (mode, p) in [(Mode::Major, KK_MAJOR), (Mode::Minor, KK_MINOR)] {
                let mut c = [0.0; 12];
                for pc in 0..12 {
                    c[pc] = p[(pc + 12 - tonic as usize) % 12];
                }
                let e = estimate_key(&c).unwrap();
                assert_eq!(e.key, Key { tonic, mode });
                assert!((e.confidence - 1.0).abs() < 1e-5);
            }
        }
        // The learned profiles must tell all 24 keys apart too (a rotation of the major one
        // that matched a minor key better would make some keys unreachable).
        for tonic in 0..12u8 {
            for (mode, p) in [(Mode::Major, LEARNED_MAJOR), (Mode::Minor, LEARNED_MINOR)] {
                let mut c = [0.0; 12];
                for pc in 0..12 {
                    c[pc] = p[(pc + 12 - tonic as usize) % 12];
                }
                assert_eq!(estimate_key_by(&c, &Profiles::LEARNED).unwrap().key, Key { tonic, mode });
            }
        }
        assert!(estimate_key(&[0.0; 12]).is_none());
        assert!(estimate_key(&[1.0; 12]).is_none());
    }
}
