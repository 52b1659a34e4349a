//! Tempo and beats from the audio alone: click tracks across 60-200 BPM, a tempo change,
//! a locked tempo, the clock holding its tempo through a break, and the demo song.

use crate::support::signals as audio_support;

use audio_support::{beat_times, clicks};
use raybeat_lab::score::{beat_f, continuity};
use raybeat_core::audio::{run_analyzer, demo_song, AnalyzerConfig};

fn run(a: &raybeat_core::audio::DecodedAudio, cfg: &AnalyzerConfig) -> raybeat_core::audio::SongAnalysis {
    run_analyzer(a, cfg, &mut |_| {}).unwrap()
}

#[test]
fn click_tracks_from_60_to_200_bpm_give_tempo_within_1_percent_and_beat_f_1() {
    for bpm in [60.0, 90.0, 120.0, 174.0, 200.0] {
        let secs = 30.0;
        let truth = beat_times(bpm, 0.25, secs);
        let s = run(&clicks(44_100, secs, &truth, 0.5), &AnalyzerConfig::default());
        let err = (s.tempo_bpm as f64 - bpm).abs() / bpm;
        let last = s.frames.last().unwrap().beat;
        // The clock keeps running after the last click: score up to half a beat after it.
        let heard: Vec<f64> = s.beats.iter().copied().filter(|b| *b < truth.last().unwrap() + 30.0 / bpm).collect();
        let f = beat_f(&truth, &heard);
        println!("{bpm} BPM: song tempo {:.2}, frame tempo {:.2} (conf {:.2}), beat F {f:.3}", s.tempo_bpm, last.bpm, last.confidence);
        assert!(err < 0.01, "{bpm} BPM estimated as {}", s.tempo_bpm);
        assert!(((last.bpm as f64 - bpm) / bpm).abs() < 0.01, "{bpm} BPM: frame tempo {}", last.bpm);
        assert_eq!(f, 1.0, "{bpm} BPM: beat F {f}, beats {:?}", &s.beats);
    }
}

#[test]
fn click_tracks_work_at_8_and_96_khz_too() {
    for sr in [8_000u32, 96_000] {
        let truth = beat_times(128.0, 0.1, 20.0);
        let s = run(&clicks(sr, 20.0, &truth, 0.5), &AnalyzerConfig::default());
        assert!((s.tempo_bpm - 128.0).abs() < 1.28, "{sr} Hz: {}", s.tempo_bpm);
        assert_eq!(beat_f(&truth, &s.beats), 1.0, "{sr} Hz");
    }
}

#[test]
fn tempo_change_from_100_to_140_bpm_is_followed_within_4_seconds() {
    let change = 20.0;
    let mut truth = beat_times(100.0, 0.3, change);
    let t0 = truth.last().unwrap() + 0.6; // one 100-BPM beat later
    let after: Vec<f64> = beat_times(140.0, t0, 45.0);
    truth.extend(&after);
    let s = run(&clicks(44_100, 45.0, &truth, 0.5), &AnalyzerConfig::default());
    // Frame tempo within 2% of 140 from 4 s after the change onwards.
    let late: Vec<_> = s.frames.iter().filter(|f| f.time >= t0 + 4.0).collect();
    let bad: Vec<_> = late.iter().filter(|f| ((f.beat.bpm - 140.0) / 140.0).abs() > 0.02).map(|f| (f.time, f.beat.bpm)).collect();
    assert!(bad.is_empty(), "tempo off after the change: {:?}", &bad[..bad.len().min(10)]);
    // Beats after the re-lock window line up with the new clicks.
    let ref_after: Vec<f64> = after.iter().copied().filter(|t| *t >= t0 + 4.0).collect();
    let est_after: Vec<f64> = s.beats.iter().copied().filter(|t| *t >= t0 + 4.0 - 0.1).collect();
    let f = raybeat_lab::score::prf(&ref_after, &est_after, 0.07).f_measure;
    assert!(f >= 0.95, "beat F after the change {f}");
}

#[test]
fn locked_bpm_is_reported_and_the_phase_still_follows_the_audio() {
    let truth = beat_times(100.0, 0.37, 25.0);
    let cfg = AnalyzerConfig { lock_bpm: Some(100.0), ..Default::default() };
    let s = run(&clicks(44_100, 25.0, &truth, 0.5), &cfg);
    assert!(s.frames.iter().all(|f| f.beat.locked && f.beat.bpm == 100.0));
    // The clock keeps running after the last click: score up to half a beat after it.
    let heard: Vec<f64> = s.beats.iter().copied().filter(|b| *b < truth.last().unwrap() + 0.3).collect();
    assert_eq!(beat_f(&truth, &heard), 1.0, "beats {:?}", s.beats);
}

#[test]
fn clock_keeps_the_last_good_tempo_through_a_silent_break() {
    // 12 s of 120 BPM clicks, 6 s of silence, then clicks again on the same grid.
    let all = beat_times(120.0, 0.2, 30.0);
    let heard: Vec<f64> = all.iter().copied().filter(|t| *t < 12.0 || *t >= 18.0).collect();
    let s = run(&clicks(44_100, 30.0, &heard, 0.5), &AnalyzerConfig::default());
    let gap_frames: Vec<_> = s.frames.iter().filter(|f| f.time > 13.0 && f.time < 18.0).collect();
    assert!(gap_frames.iter().all(|f| (f.beat.bpm - 120.0).abs() < 1.2), "tempo drifted in the break");
    let in_gap = s.beats.iter().filter(|t| **t > 12.5 && **t < 17.9).count();
    assert!((10..=12).contains(&in_gap), "the clock should keep ticking: {in_gap} beats in the break");
    assert!(beat_f(&all, &s.beats) > 0.95);
}

#[test]
fn frame_beat_fields_are_consistent() {
    let truth = beat_times(120.0, 0.2, 20.0);
    let s = run(&clicks(44_100, 20.0, &truth, 0.5), &AnalyzerConfig::default());
    let mut last_index = -1;
    for f in &s.frames {
        assert!((0.0..1.0).contains(&f.beat.phase) && (0.0..1.0).contains(&f.beat.bar_phase));
        assert!((0.0..=1.0).contains(&f.beat.pulse) && (0.0..=1.0).contains(&f.beat.confidence));
        if f.beat.on_beat {
            assert_eq!(f.beat.index, last_index + 1);
            assert_eq!(f.beat.pulse, 1.0);
        } else {
            assert_eq!(f.beat.index, last_index);
        }
        last_index = f.beat.index;
    }
    // The offline list is the live beats up to the end of the music: the clicks run to 0.3 s
    // before the end of the file, so at most the one beat after the last click is dropped.
    let ticked = s.frames.iter().filter(|f| f.beat.on_beat).count();
    assert!(s.beats.len() <= ticked && s.beats.len() + 1 >= ticked, "{} beats, {ticked} ticked", s.beats.len());
}

#[test]
fn offline_beats_end_half_a_beat_after_the_last_onset_while_the_live_clock_runs_on() {
    // 20 s of 120 BPM clicks, then 10 s of silence (a song's end: no onset follows).
    let truth = beat_times(120.0, 0.2, 20.0);
    let last_click = *truth.last().unwrap();
    let s = run(&clicks(44_100, 30.0, &truth, 0.5), &AnalyzerConfig::default());
    let last_onset = s.onsets.iter().copied().fold(f64::MIN, f64::max);
    assert!((last_onset - last_click).abs() < 0.03, "last onset {last_onset}, last click {last_click}");
    let last_beat = *s.beats.last().unwrap();
    assert!(last_beat <= last_onset + 0.5 * 0.5, "offline beat at {last_beat}, last onset {last_onset}");
    assert!((last_beat - last_click).abs() < 0.07, "the last click's beat was dropped: last beat {last_beat}");
    assert_eq!(beat_f(&truth, &s.beats), 1.0);
    // The frames are the live output: their clock keeps ticking through the silence.
    let live_after = s.frames.iter().filter(|f| f.beat.on_beat && f.time > last_click + 1.0).count();
    assert!(live_after >= 15, "live clock stopped: {live_after} beats in the last 9 s");
}

#[test]
fn trimming_the_beat_list_needs_onsets_and_keeps_beats_before_the_last_one() {
    let beats: Vec<f64> = (0..20).map(|i| i as f64 * 0.5).collect();
    let mut none = beats.clone();
    raybeat_core::audio::analyzer::trim_beats_after_the_music(&mut none, &[]);
    assert_eq!(none, beats, "no onsets: no end of the music to find");
    let mut cut = beats.clone();
    // last onset 0.2 s after the beat at 5.0 s: the 5.0 beat stays, 5.5 (0.3 s after) goes
    raybeat_core::audio::analyzer::trim_beats_after_the_music(&mut cut, &[1.0, 3.0, 5.2]);
    assert_eq!(cut, beats[..=10].to_vec());
}

#[test]
fn demo_song_beats_follow_its_tempo_changes_and_quiet_passage() {
    let d = demo_song();
    let s = run(&d.audio, &AnalyzerConfig::default());
    let f = beat_f(&d.beats, &s.beats);
    let c = continuity(&d.beats, &s.beats);
    println!("demo: beat F {f:.3}, CMLt {:.3}, tempo {:.1}", c.cml_t, s.tempo_bpm);
    assert!(f >= 0.95, "demo beat F {f}");
    assert!(c.cml_t >= 0.9, "demo CMLt {}", c.cml_t);
    // happy, then (after the break, which keeps the happy tempo) sad at a slower tempo, then
    // angry at a faster one: the frame tempo within 2% of each from 4 s after its start to
    // the start of the next (the last: to the end of the song).
    let segs = &d.tempo_segments;
    assert!(segs.len() >= 3, "the demo should change tempo twice: {segs:?}");
    for (i, &(start, bpm)) in segs.iter().enumerate() {
        let end = segs.get(i + 1).map_or(f64::INFINITY, |g| g.0);
        let frames: Vec<_> = s.frames.iter().filter(|fr| fr.time >= start + 4.0 && fr.time < end).collect();
        assert!(!frames.is_empty(), "no frames in the {bpm} BPM section");
        let bad: Vec<_> = frames.iter().filter(|fr| ((fr.beat.bpm - bpm) / bpm).abs() >= 0.02).map(|fr| (fr.time, fr.beat.bpm)).collect();
        assert!(bad.is_empty(), "{bpm} BPM from {start:.2} s not followed: {:?}", &bad[..bad.len().min(10)]);
    }
}
