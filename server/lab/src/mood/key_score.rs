//! The MIREX key score, the standard for comparing an estimated key with the truth.

use raybeat_core::mood::key::{Key, Mode};

/// MIREX key score of an estimate against the reference: 1 same key, 0.5 a fifth away
/// (same mode, either direction), 0.3 relative major/minor, 0.2 parallel, else 0.
pub fn mirex_score(estimate: Key, reference: Key) -> f32 {
    let up = (estimate.tonic as i32 - reference.tonic as i32).rem_euclid(12);
    match (estimate.mode, reference.mode) {
        _ if estimate == reference => 1.0,
        (a, b) if a == b && (up == 7 || up == 5) => 0.5,
        // relative: the minor tonic lies 9 semitones above the major tonic
        (Mode::Minor, Mode::Major) if up == 9 => 0.3,
        (Mode::Major, Mode::Minor) if up == 3 => 0.3,
        (a, b) if a != b && up == 0 => 0.2,
        _ => 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mirex_weights_follow_the_standard_table() {
        let c = Key::parse("C major").unwrap();
        let s = |k: &str| mirex_score(Key::parse(k).unwrap(), c);
        assert_eq!(s("C major"), 1.0);
        assert_eq!(s("G major"), 0.5);
        assert_eq!(s("F major"), 0.5);
        assert_eq!(s("A minor"), 0.3);
        assert_eq!(s("C minor"), 0.2);
        assert_eq!(s("D major"), 0.0);
        assert_eq!(s("E minor"), 0.0);
        let a = Key::parse("A minor").unwrap();
        assert_eq!(mirex_score(c, a), 0.3);
        assert_eq!(mirex_score(Key::parse("E minor").unwrap(), a), 0.5);
    }
}
