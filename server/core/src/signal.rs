//! Frame signals a mapping can read, parsed from strings like "hits.bass". The scene
//! catalog checks its default drivers with [`Source::parse`]; the rig reads the values.

use crate::frame::{Groups, ParamFrame, NUM_BANDS};
use std::fmt;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Group {
    Bass,
    Mid,
    High,
    All,
}

impl Group {
    fn parse(s: &str) -> Option<Group> {
        Some(match s {
            "bass" => Group::Bass,
            "mid" => Group::Mid,
            "high" => Group::High,
            "all" => Group::All,
            _ => return None,
        })
    }
    fn pick(self, g: &Groups) -> f32 {
        match self {
            Group::Bass => g.bass,
            Group::Mid => g.mid,
            Group::High => g.high,
            Group::All => g.all,
        }
    }
}

/// A frame signal.
#[derive(Debug, Clone, PartialEq)]
pub enum Source {
    Levels(Group),
    Hits(Group),
    HitIntegrals(Group),
    BeatPhase,
    BeatPulse,
    BarPhase,
    OnsetStrength,
    MoodEnergy,
    MoodValence,
    /// A named LFO; 0 while the frame does not carry it.
    Lfo(String),
    /// Spectrum band 0..63.
    Band(usize),
    /// Song time in seconds.
    Time,
    /// Always 0, so the mapping's value is its offset.
    Const,
}

#[derive(Debug, Clone, PartialEq)]
pub struct SourceError(String);

impl fmt::Display for SourceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl From<SourceError> for String {
    fn from(e: SourceError) -> String {
        e.0
    }
}

/// Longest source name accepted (`lfo:` plus a name of up to 32 bytes fits).
pub const MAX_SOURCE_LEN: usize = 40;

const KNOWN: &str = "levels.<g>, hits.<g>, hit_integrals.<g> (g = bass|mid|high|all), beat.phase, beat.pulse, beat.bar_phase, onset.strength, mood.energy, mood.valence, lfo:<name>, band:<0-63>, time, const";

impl Source {
    pub fn parse(s: &str) -> Result<Source, SourceError> {
        // A source is a short name: a long one is refused before it is echoed or stored.
        if s.len() > MAX_SOURCE_LEN {
            return Err(SourceError(format!("a source is at most {MAX_SOURCE_LEN} bytes (this one is {})", s.len())));
        }
        let bad = || SourceError(format!("unknown source {s:?} (known: {KNOWN})"));
        if let Some(name) = s.strip_prefix("lfo:") {
            if name.is_empty() || !name.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-') {
                return Err(bad());
            }
            return Ok(Source::Lfo(name.to_string()));
        }
        if let Some(n) = s.strip_prefix("band:") {
            let i: usize = n.parse().map_err(|_| bad())?;
            if i >= NUM_BANDS {
                return Err(SourceError(format!("band {i} out of range 0..{}", NUM_BANDS - 1)));
            }
            return Ok(Source::Band(i));
        }
        Ok(match s {
            "beat.phase" => Source::BeatPhase,
            "beat.pulse" => Source::BeatPulse,
            "beat.bar_phase" => Source::BarPhase,
            "onset.strength" => Source::OnsetStrength,
            "mood.energy" => Source::MoodEnergy,
            "mood.valence" => Source::MoodValence,
            "time" => Source::Time,
            "const" => Source::Const,
            _ => {
                let (head, tail) = s.split_once('.').ok_or_else(bad)?;
                let g = Group::parse(tail).ok_or_else(bad)?;
                match head {
                    "levels" => Source::Levels(g),
                    "hits" => Source::Hits(g),
                    "hit_integrals" => Source::HitIntegrals(g),
                    _ => return Err(bad()),
                }
            }
        })
    }

    /// The signal's value in this frame (may be non-finite if the frame is; callers check).
    pub fn value(&self, f: &ParamFrame) -> f32 {
        match self {
            Source::Levels(g) => g.pick(&f.levels),
            Source::Hits(g) => g.pick(&f.hits),
            Source::HitIntegrals(g) => g.pick(&f.hit_integrals),
            Source::BeatPhase => f.beat.phase,
            Source::BeatPulse => f.beat.pulse,
            Source::BarPhase => f.beat.bar_phase,
            Source::OnsetStrength => f.onset_strength,
            Source::MoodEnergy => f.mood.energy,
            Source::MoodValence => f.mood.valence,
            Source::Lfo(name) => f.lfos.get(name.as_str()).copied().unwrap_or(0.0),
            Source::Band(i) => f.bands.get(*i).copied().unwrap_or(0.0),
            Source::Time => f.time as f32,
            Source::Const => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_documented_source_parses_and_reads_its_field() {
        let mut f = ParamFrame::silent(3.0);
        f.hits.bass = 0.25;
        f.levels.mid = 0.5;
        f.hit_integrals.all = 7.0;
        f.beat.phase = 0.3;
        f.beat.pulse = 0.9;
        f.beat.bar_phase = 0.6;
        f.bands[5] = 0.7;
        f.lfos.insert("slow".into(), -0.4);
        let cases = [
            ("hits.bass", 0.25),
            ("levels.mid", 0.5),
            ("hit_integrals.all", 7.0),
            ("beat.phase", 0.3),
            ("beat.pulse", 0.9),
            ("beat.bar_phase", 0.6),
            ("band:5", 0.7),
            ("lfo:slow", -0.4),
            ("lfo:missing", 0.0),
            ("time", 3.0),
            ("const", 0.0),
        ];
        for (s, v) in cases {
            assert_eq!(Source::parse(s).unwrap().value(&f), v, "{s}");
        }
    }

    #[test]
    fn malformed_sources_are_rejected() {
        for s in ["", "hits", "hits.treble", "band:", "band:64", "band:-1", "lfo:", "lfo:a b", "lfo:<script>", "beat.tempo", "levels.bass.x"] {
            assert!(Source::parse(s).is_err(), "{s}");
        }
    }

    #[test]
    fn a_long_source_is_refused_without_being_echoed() {
        let long = format!("lfo:{}", "x".repeat(10 << 20));
        let e = Source::parse(&long).unwrap_err().to_string();
        assert!(e.len() < 200 && e.contains("at most 40 bytes"), "{} bytes: {}", e.len(), &e[..e.len().min(200)]);
        assert!(Source::parse(&format!("lfo:{}", "x".repeat(36))).is_ok(), "a 40-byte source is within the limit");
    }
}
