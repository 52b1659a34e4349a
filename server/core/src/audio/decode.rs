//! Decoding audio files into interleaved `f32` samples with symphonia.
//!
//! Supported: WAV (8/16/24/32-bit integer, 32-bit float), FLAC, MP3, OGG Vorbis and whatever
//! else symphonia's `all` feature decodes; any channel count; sample rates 8-192 kHz.
//! Every failure is an [`Error::BadInput`] naming the input and the reason: missing, empty,
//! truncated, non-audio, unsupported codec, no samples, absurd sample rate.

use crate::{Error, Result};
use std::path::Path;
use symphonia::core::codecs::audio::AudioDecoderOptions;
use symphonia::core::errors::Error as SymError;
use symphonia::core::formats::probe::Hint;
use symphonia::core::formats::{FormatOptions, TrackType};
use symphonia::core::io::MediaSourceStream;
use symphonia::core::meta::MetadataOptions;

/// Lowest sample rate the analysis accepts (Hz).
pub const MIN_SAMPLE_RATE: u32 = 8_000;
/// Highest sample rate the analysis accepts (Hz).
pub const MAX_SAMPLE_RATE: u32 = 192_000;
/// Most channels we accept (7.1 plus margin; anything beyond is almost surely a corrupt header).
pub const MAX_CHANNELS: u16 = 32;

/// Decoded PCM audio, channel-interleaved, nominally in -1..1.
#[derive(Debug, Clone, PartialEq)]
pub struct DecodedAudio {
    pub sample_rate: u32,
    pub channels: u16,
    pub interleaved: Vec<f32>,
}

impl DecodedAudio {
    /// Number of sample frames (one sample per channel).
    pub fn frames(&self) -> usize {
        if self.channels == 0 {
            0
        } else {
            self.interleaved.len() / self.channels as usize
        }
    }

    /// Duration in seconds.
    pub fn duration_s(&self) -> f64 {
        if self.sample_rate == 0 {
            0.0
        } else {
            self.frames() as f64 / self.sample_rate as f64
        }
    }

    /// The first `seconds` of the audio (all of it when shorter), whole sample frames.
    pub fn first_seconds(&self, seconds: f64) -> DecodedAudio {
        let frames = ((seconds.max(0.0) * self.sample_rate as f64) as usize).min(self.frames());
        DecodedAudio {
            sample_rate: self.sample_rate,
            channels: self.channels,
            interleaved: self.interleaved[..frames * self.channels as usize].to_vec(),
        }
    }

    /// The mean of all channels, one sample per frame.
    pub fn mono(&self) -> Vec<f32> {
        let c = self.channels.max(1) as usize;
        let inv = 1.0 / c as f32;
        self.interleaved.chunks_exact(c).map(|f| f.iter().sum::<f32>() * inv).collect()
    }

    /// Checks the format against what the analysis accepts; `what` names the input in errors.
    pub fn validate(&self, what: &str) -> Result<()> {
        validate_format(what, self.sample_rate, self.channels)?;
        if self.frames() == 0 {
            return Err(Error::bad_input(what, "contains no audio samples (zero-length)"));
        }
        Ok(())
    }
}

/// Rejects sample rates and channel counts outside what the analysis supports.
pub fn validate_format(what: &str, sample_rate: u32, channels: u16) -> Result<()> {
    if !(MIN_SAMPLE_RATE..=MAX_SAMPLE_RATE).contains(&sample_rate) {
        return Err(Error::bad_input(
            what,
            format!("sample rate {sample_rate} Hz is outside the supported {MIN_SAMPLE_RATE}-{MAX_SAMPLE_RATE} Hz"),
        ));
    }
    if channels == 0 || channels > MAX_CHANNELS {
        return Err(Error::bad_input(what, format!("{channels} channels (supported: 1-{MAX_CHANNELS})")));
    }
    Ok(())
}

/// Decodes a file; the extension is only a hint, the content decides.
pub fn decode_file(path: &Path) -> Result<DecodedAudio> {
    let what = path.display().to_string();
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(Error::bad_input(what, "file not found"));
        }
        Err(e) if path.is_dir() => return Err(Error::bad_input(what, format!("is a directory ({e})"))),
        Err(e) => return Err(Error::user_file(path, e)),
    };
    let ext = path.extension().and_then(|e| e.to_str());
    decode_named(bytes, ext, &what)
}

/// Decodes bytes from an upload; `name_hint` (a file name or extension) only helps the probe.
pub fn decode_bytes(bytes: Vec<u8>, name_hint: Option<&str>) -> Result<DecodedAudio> {
    let what = name_hint.unwrap_or("uploaded audio").to_string();
    let ext = name_hint.and_then(|n| Path::new(n).extension().and_then(|e| e.to_str()).or(Some(n)));
    decode_named(bytes, ext, &what)
}

fn decode_named(bytes: Vec<u8>, ext: Option<&str>, what: &str) -> Result<DecodedAudio> {
    if bytes.is_empty() {
        return Err(Error::bad_input(what, "file is empty"));
    }
    let mut hint = Hint::new();
    if let Some(e) = ext {
        hint.with_extension(e);
    }
    let mss = MediaSourceStream::new(Box::new(std::io::Cursor::new(bytes)), Default::default());
    let mut format = symphonia::default::get_probe()
        .probe(&hint, mss, FormatOptions::default(), MetadataOptions::default())
        .map_err(|e| Error::bad_input(what, format!("not a recognised audio file ({})", describe(&e))))?;
    let track = format
        .default_track(TrackType::Audio)
        .ok_or_else(|| Error::bad_input(what, "contains no audio track"))?;
    let track_id = track.id;
    let params = track
        .codec_params
        .as_ref()
        .and_then(|p| p.audio())
        .ok_or_else(|| Error::bad_input(what, "audio track has no codec parameters"))?
        .clone();
    let mut decoder = symphonia::default::get_codecs()
        .make_audio_decoder(&params, &AudioDecoderOptions::default())
        .map_err(|e| Error::bad_input(what, format!("unsupported codec ({})", describe(&e))))?;

    let mut out: Vec<f32> = Vec::new();
    let mut scratch: Vec<f32> = Vec::new();
    let mut rate = params.sample_rate.unwrap_or(0);
    let mut channels = params.channels.as_ref().map(|c| c.count() as u16).unwrap_or(0);
    let mut decode_errors = 0usize;
    let mut packets_ok = 0usize;
    loop {
        let packet = match format.next_packet() {
            Ok(Some(p)) => p,
            Ok(None) => break,
            // A stream cut short ends decoding; what was decoded so far is kept.
            Err(SymError::IoError(_)) => break,
            Err(e) => {
                if packets_ok == 0 {
                    return Err(Error::bad_input(what, format!("corrupt or truncated ({})", describe(&e))));
                }
                break;
            }
        };
        if packet.track_id != track_id {
            continue;
        }
        match decoder.decode(&packet) {
            Ok(buf) => {
                let spec = buf.spec();
                rate = spec.rate();
                let ch = spec.channels().count() as u16;
                if channels != 0 && ch != channels && packets_ok > 0 {
                    return Err(Error::bad_input(what, "channel count changes mid-stream (unsupported)"));
                }
                channels = ch;
                if ch == 0 || ch > MAX_CHANNELS {
                    return Err(Error::bad_input(what, format!("{ch} channels (supported: 1-{MAX_CHANNELS})")));
                }
                buf.copy_to_vec_interleaved(&mut scratch);
                out.extend_from_slice(&scratch);
                packets_ok += 1;
            }
            // Corrupt packets are skipped, as players do; too many means it isn't this codec.
            Err(SymError::DecodeError(_)) | Err(SymError::IoError(_)) => {
                decode_errors += 1;
                if decode_errors > 64 && packets_ok == 0 {
                    return Err(Error::bad_input(what, "no packet could be decoded (corrupt data)"));
                }
            }
            Err(e) => return Err(Error::bad_input(what, format!("decoding failed ({})", describe(&e)))),
        }
    }
    validate_format(what, rate, channels)?;
    // Decoders can emit non-finite floats for corrupt float WAVs: sanitise once here too.
    for s in out.iter_mut() {
        if !s.is_finite() {
            *s = 0.0;
        }
    }
    let audio = DecodedAudio { sample_rate: rate, channels, interleaved: out };
    audio.validate(what)?;
    Ok(audio)
}

fn describe(e: &SymError) -> String {
    match e {
        SymError::Unsupported(s) => format!("unsupported: {s}"),
        SymError::DecodeError(s) => format!("malformed: {s}"),
        SymError::IoError(io) => format!("read error: {io}"),
        other => other.to_string(),
    }
}

/// Encodes audio as a 16-bit PCM WAV (what the server hands to the page's `<audio>`).
/// Samples are clamped to -1..1 and rounded to nearest.
pub fn encode_wav_i16(audio: &DecodedAudio) -> Vec<u8> {
    encode_wav(audio, WavFormat::Int16)
}

/// Sample formats [`encode_wav`] writes (tests use every one to exercise the decoder).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WavFormat {
    UInt8,
    Int16,
    Int24,
    Int32,
    Float32,
}

impl WavFormat {
    fn bits(self) -> u16 {
        match self {
            WavFormat::UInt8 => 8,
            WavFormat::Int16 => 16,
            WavFormat::Int24 => 24,
            WavFormat::Int32 | WavFormat::Float32 => 32,
        }
    }
}

/// Encodes audio as a canonical RIFF/WAVE file in the given sample format.
pub fn encode_wav(audio: &DecodedAudio, fmt: WavFormat) -> Vec<u8> {
    let bytes_per_sample = (fmt.bits() / 8) as usize;
    let data_len = audio.interleaved.len() * bytes_per_sample;
    let mut v = Vec::with_capacity(44 + data_len);
    let format_tag: u16 = if fmt == WavFormat::Float32 { 3 } else { 1 };
    let block_align = audio.channels as usize * bytes_per_sample;
    v.extend_from_slice(b"RIFF");
    v.extend_from_slice(&((36 + data_len) as u32).to_le_bytes());
    v.extend_from_slice(b"WAVEfmt ");
    v.extend_from_slice(&16u32.to_le_bytes());
    v.extend_from_slice(&format_tag.to_le_bytes());
    v.extend_from_slice(&audio.channels.to_le_bytes());
    v.extend_from_slice(&audio.sample_rate.to_le_bytes());
    v.extend_from_slice(&((audio.sample_rate as usize * block_align) as u32).to_le_bytes());
    v.extend_from_slice(&(block_align as u16).to_le_bytes());
    v.extend_from_slice(&fmt.bits().to_le_bytes());
    v.extend_from_slice(b"data");
    v.extend_from_slice(&(data_len as u32).to_le_bytes());
    for &s in &audio.interleaved {
        let s = if s.is_finite() { s.clamp(-1.0, 1.0) } else { 0.0 };
        match fmt {
            WavFormat::UInt8 => v.push(((s * 127.0).round() + 128.0) as u8),
            WavFormat::Int16 => v.extend_from_slice(&((s * 32767.0).round() as i16).to_le_bytes()),
            WavFormat::Int24 => {
                let x = (s as f64 * 8_388_607.0).round() as i32;
                v.extend_from_slice(&x.to_le_bytes()[..3]);
            }
            WavFormat::Int32 => {
                let x = (s as f64 * 2_147_483_647.0).round() as i32;
                v.extend_from_slice(&x.to_le_bytes());
            }
            WavFormat::Float32 => v.extend_from_slice(&s.to_le_bytes()),
        }
    }
    v
}
