//! Decoding: every supported format, channel layout and sample rate, and every bad input
//! the issue lists gets a typed `BadInput` error naming the file (never a panic).

use raybeat_core::audio::decode::{decode_bytes, decode_file, encode_wav, encode_wav_i16, DecodedAudio, WavFormat};
use raybeat_core::Error;
use std::path::{Path, PathBuf};

fn data(name: &str) -> PathBuf {
    crate::support::repo("tests/data").join(name)
}

fn sine(sr: u32, channels: u16, secs: f64, amp: f32) -> DecodedAudio {
    let n = (sr as f64 * secs) as usize;
    let mut v = Vec::with_capacity(n * channels as usize);
    for i in 0..n {
        for c in 0..channels {
            let f = 440.0 * (c as f64 + 1.0);
            v.push(amp * (std::f64::consts::TAU * f * i as f64 / sr as f64).sin() as f32);
        }
    }
    DecodedAudio { sample_rate: sr, channels, interleaved: v }
}

fn assert_bad_input(r: raybeat_core::Result<DecodedAudio>, what: &str, reason_has: &str) {
    match r {
        Err(Error::BadInput { what: w, reason }) => {
            assert!(w.contains(what), "error names {w:?}, expected {what:?}");
            assert!(reason.contains(reason_has), "reason {reason:?} lacks {reason_has:?}");
        }
        Err(e) => panic!("expected BadInput, got {e:?}"),
        Ok(a) => panic!("expected an error, decoded {} frames", a.frames()),
    }
}

#[test]
fn wav_in_every_sample_format_round_trips_within_its_quantisation() {
    let src = sine(44_100, 2, 0.25, 0.7);
    for (fmt, tol) in [
        (WavFormat::UInt8, 1.0 / 100.0),
        (WavFormat::Int16, 2.0 / 32_768.0), // we scale by 32767, symphonia by 32768
        (WavFormat::Int24, 1e-6),
        (WavFormat::Int32, 1e-6),
        (WavFormat::Float32, 0.0),
    ] {
        let got = decode_bytes(encode_wav(&src, fmt), Some("x.wav")).unwrap();
        assert_eq!((got.sample_rate, got.channels, got.frames()), (44_100, 2, src.frames()), "{fmt:?}");
        let err = got.interleaved.iter().zip(&src.interleaved).map(|(a, b)| (a - b).abs()).fold(0.0, f32::max);
        assert!(err <= tol, "{fmt:?}: max error {err}");
    }
}

#[test]
fn any_sample_rate_from_8_to_192_khz_and_up_to_8_channels_decodes() {
    for sr in [8_000, 11_025, 22_050, 44_100, 48_000, 96_000, 192_000] {
        for ch in [1u16, 2, 6, 8] {
            let got = decode_bytes(encode_wav_i16(&sine(sr, ch, 0.05, 0.5)), None).unwrap();
            assert_eq!((got.sample_rate, got.channels), (sr, ch));
            assert_eq!(got.frames(), (sr as f64 * 0.05) as usize);
        }
    }
}

#[test]
fn flac_mp3_and_ogg_vorbis_fixtures_decode_to_the_stereo_sine() {
    for name in ["sine440_880_stereo.flac", "sine440_880_stereo.mp3", "sine440_880_stereo.ogg"] {
        let a = decode_file(&data(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!((a.sample_rate, a.channels), (22_050, 2), "{name}");
        // 0.5 s, give or take codec padding.
        assert!((a.duration_s() - 0.5).abs() < 0.08, "{name}: {} s", a.duration_s());
        let peak = a.interleaved.iter().fold(0.0f32, |m, v| m.max(v.abs()));
        // ffmpeg's sine source has amplitude 1/8, halved when the fixture was made: 0.0625.
        assert!((0.05..0.08).contains(&peak), "{name}: peak {peak}");
    }
}

#[test]
fn mono_mix_is_the_channel_mean() {
    let a = DecodedAudio { sample_rate: 8000, channels: 2, interleaved: vec![1.0, 0.0, 0.5, -0.5] };
    assert_eq!(a.mono(), vec![0.5, 0.0]);
    assert_eq!(a.frames(), 2);
    assert_eq!(a.duration_s(), 2.0 / 8000.0);
}

#[test]
fn content_not_extension_decides_the_format() {
    let wav = encode_wav_i16(&sine(16_000, 1, 0.1, 0.5));
    let got = decode_bytes(wav, Some("actually-a-wav.mp3")).unwrap();
    assert_eq!(got.sample_rate, 16_000);
}

#[test]
fn missing_file_is_bad_input_naming_it() {
    assert_bad_input(decode_file(Path::new("/nonexistent/song.wav")), "/nonexistent/song.wav", "not found");
}

#[test]
fn directory_is_bad_input() {
    let r = decode_file(&crate::support::repo(""));
    assert!(matches!(r, Err(ref e) if e.is_bad_input()), "{r:?}");
}

#[test]
fn empty_file_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("empty.wav");
    std::fs::write(&p, b"").unwrap();
    assert_bad_input(decode_file(&p), "empty.wav", "empty");
}

#[test]
fn non_audio_files_are_bad_input() {
    assert_bad_input(decode_bytes(b"hello, this is a text file\n".repeat(50), Some("notes.txt")), "notes.txt", "not a recognised audio file");
    let png = b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR\0\0\0\x01\0\0\0\x01\x08\x02\0\0\0\x90wS\xde".to_vec();
    assert_bad_input(decode_bytes(png, Some("x.png")), "x.png", "not a recognised audio file");
}

#[test]
fn wav_cut_inside_its_header_is_bad_input() {
    let wav = encode_wav_i16(&sine(44_100, 2, 0.1, 0.5));
    for cut in [4usize, 12, 30, 43] {
        let r = decode_bytes(wav[..cut].to_vec(), Some("cut.wav"));
        assert!(matches!(r, Err(Error::BadInput { .. })), "cut at {cut}: {r:?}");
    }
}

#[test]
fn wav_cut_inside_its_data_keeps_the_samples_that_are_there() {
    let src = sine(44_100, 2, 0.2, 0.5);
    let wav = encode_wav_i16(&src);
    let cut = 44 + 4 * 3000 + 2; // 3000 whole stereo frames and half a sample
    let got = decode_bytes(wav[..cut].to_vec(), Some("truncated.wav")).unwrap();
    assert!(got.frames() >= 2000 && got.frames() <= 3000, "{} frames", got.frames());
    assert!(got.interleaved.iter().all(|v| v.is_finite()));
}

#[test]
fn truncated_flac_and_mp3_decode_what_is_there_or_fail_cleanly() {
    for name in ["sine440_880_stereo.flac", "sine440_880_stereo.mp3", "sine440_880_stereo.ogg"] {
        let bytes = std::fs::read(data(name)).unwrap();
        for frac in [0.05, 0.5] {
            let cut = (bytes.len() as f64 * frac) as usize;
            match decode_bytes(bytes[..cut].to_vec(), Some(name)) {
                Ok(a) => {
                    assert!(a.duration_s() <= 0.55 && a.interleaved.iter().all(|v| v.is_finite()), "{name}")
                }
                Err(e) => assert!(e.is_bad_input(), "{name} cut at {cut}: {e:?}"),
            }
        }
    }
}

#[test]
fn unsupported_codec_is_bad_input() {
    // Ogg Opus: a real audio file whose codec symphonia does not decode.
    let r = decode_file(&data("sine440_880_stereo.opus.ogg"));
    assert!(matches!(r, Err(Error::BadInput { .. })), "{r:?}");
}

#[test]
fn zero_length_wav_is_bad_input() {
    let wav = encode_wav_i16(&DecodedAudio { sample_rate: 44_100, channels: 2, interleaved: vec![] });
    assert_bad_input(decode_bytes(wav, Some("silent0.wav")), "silent0.wav", "no audio samples");
}

#[test]
fn absurd_sample_rates_in_a_header_are_bad_input() {
    for sr in [1u32, 4_000, 400_000, 3_000_000] {
        let wav = encode_wav_i16(&DecodedAudio { sample_rate: sr, channels: 1, interleaved: vec![0.1; 1000] });
        let r = decode_bytes(wav, Some("odd.wav"));
        assert!(matches!(r, Err(Error::BadInput { .. })), "{sr} Hz: {r:?}");
    }
}

#[test]
fn float_wav_with_nan_and_inf_samples_is_sanitised() {
    let src = DecodedAudio { sample_rate: 8000, channels: 1, interleaved: vec![0.1, f32::NAN, f32::INFINITY, -0.2] };
    // encode_wav would clamp them: write the raw floats into a float WAV by hand.
    let mut wav = encode_wav(&src, WavFormat::Float32);
    let data_at = wav.len() - 16;
    for (i, v) in src.interleaved.iter().enumerate() {
        wav[data_at + 4 * i..data_at + 4 * i + 4].copy_from_slice(&v.to_le_bytes());
    }
    let got = decode_bytes(wav, Some("nan.wav")).unwrap();
    assert_eq!(got.interleaved, vec![0.1, 0.0, 0.0, -0.2]);
}

/// One seeded corruption of `bytes`: bit flips, a cut, garbage in the header, random bytes
/// inserted, a stretch zeroed or repeated (what a broken download or a bad disk produces).
fn corrupt(bytes: &[u8], rng: &mut impl rand::Rng) -> Vec<u8> {
    let mut b = bytes.to_vec();
    // every seed file is non-empty, so each position range below is too
    match rng.random_range(0..6) {
        0 => {
            for _ in 0..rng.random_range(1..50) {
                let i = rng.random_range(0..b.len());
                b[i] ^= 1 << rng.random_range(0..8);
            }
        }
        1 => b.truncate(rng.random_range(0..b.len())),
        2 => {
            for _ in 0..rng.random_range(1..7) {
                let i = rng.random_range(0..b.len().min(64));
                b[i] = rng.random();
            }
        }
        3 => {
            let i = rng.random_range(0..b.len());
            let junk: Vec<u8> = (0..rng.random_range(1..500)).map(|_| rng.random()).collect();
            b.splice(i..i, junk);
        }
        4 => {
            let i = rng.random_range(0..b.len());
            let end = (i + rng.random_range(1..4096)).min(b.len());
            b[i..end].fill(0);
        }
        _ => {
            let i = rng.random_range(0..b.len());
            let end = (i + rng.random_range(1..2000)).min(b.len());
            let chunk = b[i..end].repeat(rng.random_range(2..5));
            b.splice(i..i, chunk);
        }
    }
    b
}

#[test]
fn corrupted_files_of_every_format_decode_or_fail_as_bad_input_and_analyse_to_finite_frames() {
    use rand::SeedableRng;
    let mut seeds: Vec<(String, Vec<u8>)> = ["sine440_880_stereo.flac", "sine440_880_stereo.mp3", "sine440_880_stereo.ogg", "sine440_880_stereo.opus.ogg"]
        .iter()
        .map(|n| (n.to_string(), std::fs::read(data(n)).unwrap()))
        .collect();
    for (fmt, sr, ch) in [(WavFormat::UInt8, 8_000, 1), (WavFormat::Int16, 44_100, 2), (WavFormat::Int24, 48_000, 3), (WavFormat::Int32, 96_000, 1), (WavFormat::Float32, 22_050, 2)] {
        seeds.push((format!("{fmt:?}.wav"), encode_wav(&sine(sr, ch, 0.4, 0.5), fmt)));
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2026);
    let cfg = raybeat_core::audio::AnalyzerConfig::default();
    let (mut all_decoded, mut all_refused) = (0, 0);
    for (name, bytes) in &seeds {
        let (mut decoded, mut refused) = (0, 0);
        for case in 0..40 {
            let b = corrupt(bytes, &mut rng);
            match decode_bytes(b, Some(name)) {
                Ok(a) => {
                    decoded += 1;
                    assert!(a.interleaved.iter().all(|v| v.is_finite()), "{name} case {case}: non-finite sample");
                    match raybeat_core::audio::run_analyzer(&a, &cfg, &mut |_| {}) {
                        Ok(s) => assert!(s.frames.iter().all(|f| f.all_finite()), "{name} case {case}: non-finite frame"),
                        Err(e) => assert!(e.is_bad_input(), "{name} case {case}: analysis failed with {e:?}"),
                    }
                }
                Err(e) => {
                    refused += 1;
                    assert!(e.is_bad_input(), "{name} case {case}: {e:?}");
                }
            }
        }
        println!("{name}: {decoded} decoded, {refused} refused as bad input");
        all_decoded += decoded;
        all_refused += refused;
    }
    // both paths ran: many corruptions still decode (what is there is kept), many are refused
    // (the 4.8 kB Vorbis fixture is one Ogg page, whose checksum fails on almost any change;
    // Opus has no decoder here, so every case of it is refused)
    assert!(all_decoded >= 100 && all_refused >= 100, "{all_decoded} decoded, {all_refused} refused");
}
