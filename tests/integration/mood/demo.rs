//! The demo song is a showcase of the three moods (issue 19): each of its mood sections,
//! and every 10 s timeline window that lies inside one, reads the mood it was written in,
//! and the live tracker shows each section's configuration class while it plays.

use raybeat_core::audio::demo_song;
use raybeat_core::mood::{mood_of_mono, mood_of_song};

#[test]
fn each_demo_section_reads_the_mood_it_was_written_in() {
    let demo = demo_song();
    let mono = demo.audio.mono();
    let sr = demo.audio.sample_rate as f64;
    for s in demo.sections.iter().filter(|s| s.mood != "break") {
        let part = &mono[(s.start_s * sr) as usize..((s.end_s * sr) as usize).min(mono.len())];
        let m = mood_of_mono(part, demo.audio.sample_rate).expect("mood of a section");
        println!("{} {:.1}-{:.1} s: {} (p {:?}), energy {:.2}, valence {:.2}, {}", s.mood, s.start_s, s.end_s, m.label, m.probs, m.energy, m.valence, m.key);
        assert_eq!(m.label, s.mood, "section {:.1}-{:.1} s written {} reads {} (energy {:.2}, valence {:.2})", s.start_s, s.end_s, s.mood, m.label, m.energy, m.valence);
    }
}

#[test]
fn every_timeline_window_inside_a_mood_section_reads_that_mood() {
    let demo = demo_song();
    let m = mood_of_song(&demo.audio).expect("mood of the demo");
    let mut checked = 0;
    for w in &m.timeline {
        let Some(s) = demo.sections.iter().find(|s| s.start_s <= w.start_s as f64 + 1e-3 && w.end_s as f64 <= s.end_s + 1e-3) else { continue };
        if s.mood == "break" {
            continue;
        }
        println!("{:.0}-{:.0} s ({}): {} e {:.2} v {:.2}", w.start_s, w.end_s, s.mood, w.label, w.energy, w.valence);
        assert_eq!(w.label, s.mood, "window {:.0}-{:.0} s", w.start_s, w.end_s);
        checked += 1;
    }
    assert!(checked >= 5, "only {checked} windows lie inside a mood section");
}
