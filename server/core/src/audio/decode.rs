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

/// Caps on what one decode may produce, checked against the container's header before any
/// sample is decoded and again while decoding (a header may lie or say nothing), so a small
/// file that expands to hours of audio is refused before the memory is taken.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecodeLimits {
    /// Longest song accepted (seconds).
    pub max_duration_s: f64,
    /// Most bytes of decoded interleaved f32 samples.
    pub max_decoded_bytes: u64,
}

impl DecodeLimits {
    /// No limit (the command line: a user's own file on their own machine).
    pub const NONE: DecodeLimits = DecodeLimits { max_duration_s: f64::INFINITY, max_decoded_bytes: u64::MAX };

    /// The server's defaults: two hours, and the decoded size of two hours of 48 kHz stereo
    /// (2.76 GB; more channels or a higher rate reach this before the duration cap).
    pub fn server_default() -> DecodeLimits {
        DecodeLimits::with_duration(7200.0)
    }

    /// `max_duration_s`, with the decoded-size cap that duration implies at 48 kHz stereo.
    pub fn with_duration(max_duration_s: f64) -> DecodeLimits {
        DecodeLimits { max_duration_s, max_decoded_bytes: (max_duration_s * 48_000.0 * 2.0 * 4.0) as u64 }
    }

    /// Err(OverLimit) when `frames` sample frames of `channels` at `rate` exceed a cap;
    /// `stated` says whether the figure comes from the header or from decoding.
    fn check(&self, what: &str, frames: u64, rate: u32, channels: u16, stated: &str) -> Result<()> {
        let seconds = frames as f64 / rate.max(1) as f64;
        if seconds > self.max_duration_s {
            return Err(Error::OverLimit {
                what: what.into(),
                reason: format!("{stated} {} long; the limit is {} (setting --max-song-minutes)", clock(seconds), clock(self.max_duration_s)),
                code: "too_long",
            });
        }
        let bytes = frames.saturating_mul(channels as u64).saturating_mul(4);
        if bytes > self.max_decoded_bytes {
            return Err(Error::OverLimit {
                what: what.into(),
                reason: format!(
                    "{stated} {} MB of decoded samples ({channels} channels at {rate} Hz); the limit is {} MB (setting --max-decoded-mb)",
                    bytes / 1_000_000,
                    self.max_decoded_bytes / 1_000_000
                ),
                code: "too_large",
            });
        }
        Ok(())
    }
}

/// `h:mm:ss` for limits and durations in messages.
fn clock(seconds: f64) -> String {
    let s = seconds.max(0.0).round() as u64;
    format!("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
}

/// The container a file turned out to be (by its content, not its name): the extension the
/// server stores it under and the only media type it serves it as.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Container {
    Wav,
    Flac,
    Mp3,
    Ogg,
    Aiff,
    Caf,
    Mp4,
    Matroska,
    Aac,
}

impl Container {
    /// Every container, for the start-up scan (each is found again under its extension).
    pub const ALL: [Container; 9] =
        [Container::Wav, Container::Flac, Container::Mp3, Container::Ogg, Container::Aiff, Container::Caf, Container::Mp4, Container::Matroska, Container::Aac];

    fn from_short_name(name: &str) -> Option<Container> {
        Some(match name {
            "wave" => Container::Wav,
            "flac" => Container::Flac,
            "mp1" | "mp2" | "mp3" => Container::Mp3,
            "ogg" => Container::Ogg,
            "aiff" => Container::Aiff,
            "caf" => Container::Caf,
            "isomp4" => Container::Mp4,
            "matroska" | "mkv" => Container::Matroska,
            "aac" => Container::Aac,
            _ => return None,
        })
    }

    /// The extension uploads of this container are stored under.
    pub fn extension(self) -> &'static str {
        match self {
            Container::Wav => "wav",
            Container::Flac => "flac",
            Container::Mp3 => "mp3",
            Container::Ogg => "ogg",
            Container::Aiff => "aiff",
            Container::Caf => "caf",
            Container::Mp4 => "m4a",
            Container::Matroska => "mka",
            Container::Aac => "aac",
        }
    }

    /// Other extensions a library folder may use for this container.
    pub fn aliases(self) -> &'static [&'static str] {
        match self {
            Container::Ogg => &["oga", "opus"],
            Container::Aiff => &["aif"],
            Container::Mp4 => &["mp4"],
            Container::Matroska => &["webm"],
            _ => &[],
        }
    }

    /// The media type the audio route serves it as (always `audio/*`).
    pub fn mime(self) -> &'static str {
        match self {
            Container::Wav => "audio/wav",
            Container::Flac => "audio/flac",
            Container::Mp3 => "audio/mpeg",
            Container::Ogg => "audio/ogg",
            Container::Aiff => "audio/aiff",
            Container::Caf => "audio/x-caf",
            Container::Mp4 => "audio/mp4",
            Container::Matroska => "audio/webm",
            Container::Aac => "audio/aac",
        }
    }

    /// The container a file name's extension claims (library files before they are decoded).
    pub fn from_extension(ext: &str) -> Option<Container> {
        let ext = ext.to_ascii_lowercase();
        Container::ALL.into_iter().find(|c| c.extension() == ext || c.aliases().contains(&ext.as_str()))
    }
}

/// Decoded audio and the container it came in.
#[derive(Debug, Clone, PartialEq)]
pub struct Decoded {
    pub audio: DecodedAudio,
    pub container: Container,
}

/// Decodes a file; the extension is only a hint, the content decides. No limits (the
/// command line); the server uses [`decode_file_limited`].
pub fn decode_file(path: &Path) -> Result<DecodedAudio> {
    decode_file_limited(path, &DecodeLimits::NONE).map(|d| d.audio)
}

/// Decodes a file, streaming it from disk (never read whole into memory), within `limits`.
pub fn decode_file_limited(path: &Path, limits: &DecodeLimits) -> Result<Decoded> {
    let what = path.display().to_string();
    let file = open_audio_file(path)?;
    let ext = path.extension().and_then(|e| e.to_str());
    decode_source(Box::new(file), ext, &what, limits, None).map(|(d, _)| d)
}

/// What [`probe_file`] learns without decoding the whole file.
#[derive(Debug, Clone, PartialEq)]
pub struct Probe {
    pub container: Container,
    pub sample_rate: u32,
    pub channels: u16,
    /// From the header, when it states the length.
    pub duration_s: Option<f64>,
}

/// Packets [`probe_file`] decodes to be sure the content is audio it can decode.
const PROBE_PACKETS: usize = 16;

/// Checks a file the way an upload is checked before it is accepted: the container and
/// codec are recognised, the header's length is within `limits`, and the first packets
/// decode. Cheap (a few packets), so the request can answer at once and the whole decode
/// waits for an analysis worker.
pub fn probe_file(path: &Path, limits: &DecodeLimits) -> Result<Probe> {
    let what = path.display().to_string();
    let file = std::fs::File::open(path).map_err(|e| Error::user_file(path, e))?;
    let ext = path.extension().and_then(|e| e.to_str());
    let (d, stated) = decode_source(Box::new(file), ext, &what, limits, Some(PROBE_PACKETS))?;
    let rate = d.audio.sample_rate;
    Ok(Probe { container: d.container, sample_rate: rate, channels: d.audio.channels, duration_s: stated.map(|n| n as f64 / rate as f64) })
}

/// Decodes bytes from an upload; `name_hint` (a file name or extension) only helps the probe.
pub fn decode_bytes(bytes: Vec<u8>, name_hint: Option<&str>) -> Result<DecodedAudio> {
    let what = name_hint.unwrap_or("uploaded audio").to_string();
    if bytes.is_empty() {
        return Err(Error::bad_input(what, "file is empty"));
    }
    let ext = name_hint.and_then(|n| Path::new(n).extension().and_then(|e| e.to_str()).or(Some(n)));
    decode_source(Box::new(std::io::Cursor::new(bytes)), ext, &what, &DecodeLimits::NONE, None).map(|(d, _)| d.audio)
}

/// Decodes `source` within `limits`, all of it or (with `max_packets`) its first packets,
/// into memory; also returns the length in sample frames the header states, if it does.
fn decode_source(
    source: Box<dyn symphonia::core::io::MediaSource>,
    ext: Option<&str>,
    what: &str,
    limits: &DecodeLimits,
    max_packets: Option<usize>,
) -> Result<(Decoded, Option<u64>)> {
    let mut out: Vec<f32> = Vec::new();
    let stated = std::cell::Cell::new(None);
    let end = decode_stream(source, ext, what, limits, max_packets, &mut |h| stated.set(h.stated_frames), &mut |c| {
        // The header's length was checked against the limits; when it fits it is reserved
        // at once (growing by doubling would briefly hold 1.5x the audio). A header that
        // understates is caught by the same check on the decoded count.
        if let (0, Some(n), None) = (out.capacity(), stated.get(), max_packets) {
            out.reserve_exact((n as usize).saturating_mul(c.channels as usize));
        }
        out.extend_from_slice(c.samples);
        Ok(())
    })?;
    out.shrink_to_fit();
    let audio = DecodedAudio { sample_rate: end.sample_rate, channels: end.channels, interleaved: out };
    audio.validate(what)?;
    Ok((Decoded { audio, container: end.container }, end.stated_frames))
}

/// What a stream's header says, before any packet is decoded.
#[derive(Debug, Clone, PartialEq)]
pub struct StreamHeader {
    pub container: Container,
    /// Length in sample frames, when the header states it (already checked against the limits).
    pub stated_frames: Option<u64>,
    /// 0 when the header does not say (the first packet will).
    pub sample_rate: u32,
    pub channels: u16,
    pub tags: Tags,
}

/// The song's own description of itself, from the file's tags (ID3, Vorbis comments, RIFF INFO).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Tags {
    pub title: Option<String>,
    pub artist: Option<String>,
    pub album: Option<String>,
    pub track: Option<u32>,
}

/// The longest tag value kept (a hostile file may carry megabytes in a title).
const MAX_TAG_CHARS: usize = 200;

impl Tags {
    fn from_reader(format: &mut dyn symphonia::core::formats::FormatReader) -> Tags {
        use symphonia::core::meta::StandardTag as S;
        let mut tags = Tags::default();
        let mut meta = format.metadata();
        meta.skip_to_latest();
        let Some(rev) = meta.current() else { return tags };
        let text = |s: &str| {
            let t: String = s.trim().chars().filter(|c| !c.is_control()).take(MAX_TAG_CHARS).collect();
            (!t.is_empty()).then_some(t)
        };
        for tag in rev.media.tags.iter().chain(rev.per_track.iter().flat_map(|t| t.metadata.tags.iter())) {
            match &tag.std {
                Some(S::TrackTitle(s)) if tags.title.is_none() => tags.title = text(s),
                Some(S::Artist(s)) if tags.artist.is_none() => tags.artist = text(s),
                Some(S::AlbumArtist(s)) if tags.artist.is_none() => tags.artist = text(s),
                Some(S::Album(s)) if tags.album.is_none() => tags.album = text(s),
                Some(S::TrackNumber(n)) if tags.track.is_none() => tags.track = u32::try_from(*n).ok(),
                _ => {}
            }
        }
        tags
    }
}

/// A decoded packet's samples, interleaved, finite (non-finite values are zeroed).
pub struct Chunk<'a> {
    pub sample_rate: u32,
    pub channels: u16,
    pub samples: &'a [f32],
}

/// How a stream ended.
#[derive(Debug, Clone, PartialEq)]
pub struct StreamEnd {
    pub container: Container,
    pub sample_rate: u32,
    pub channels: u16,
    /// Sample frames decoded.
    pub frames: u64,
    pub stated_frames: Option<u64>,
    pub tags: Tags,
}

impl StreamEnd {
    pub fn duration_s(&self) -> f64 {
        if self.sample_rate == 0 { 0.0 } else { self.frames as f64 / self.sample_rate as f64 }
    }
}

/// Decodes a file packet by packet, handing each packet's samples to `sink` as it goes: the
/// memory held is one packet, whatever the song's length (the analysis of a library song
/// runs this way). `on_header` sees the header first. `sink` may stop the decode by
/// returning an error (a song deleted while it was analysed), which is passed on.
pub fn stream_file(
    path: &Path,
    limits: &DecodeLimits,
    on_header: &mut dyn FnMut(&StreamHeader),
    sink: &mut dyn FnMut(Chunk<'_>) -> Result<()>,
) -> Result<StreamEnd> {
    let what = path.display().to_string();
    let file = open_audio_file(path)?;
    let ext = path.extension().and_then(|e| e.to_str());
    decode_stream(Box::new(file), ext, &what, limits, None, on_header, sink)
}

/// Opens a file to decode, with the errors a user understands (missing, a folder, empty).
fn open_audio_file(path: &Path) -> Result<std::fs::File> {
    let what = path.display().to_string();
    let file = match std::fs::File::open(path) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(Error::bad_input(what, "file not found"));
        }
        Err(e) => return Err(Error::user_file(path, e)),
    };
    let meta = file.metadata().map_err(|e| Error::user_file(path, e))?;
    if meta.is_dir() {
        return Err(Error::bad_input(what, "is a directory"));
    }
    if meta.len() == 0 {
        return Err(Error::bad_input(what, "file is empty"));
    }
    Ok(file)
}

/// The decode loop under every entry point: probe, header checks, then packets to `sink`.
fn decode_stream(
    source: Box<dyn symphonia::core::io::MediaSource>,
    ext: Option<&str>,
    what: &str,
    limits: &DecodeLimits,
    max_packets: Option<usize>,
    on_header: &mut dyn FnMut(&StreamHeader),
    sink: &mut dyn FnMut(Chunk<'_>) -> Result<()>,
) -> Result<StreamEnd> {
    let mut hint = Hint::new();
    if let Some(e) = ext {
        hint.with_extension(e);
    }
    let mss = MediaSourceStream::new(source, Default::default());
    let meta_opts = MetadataOptions::default();
    let mut format = symphonia::default::get_probe()
        .probe(&hint, mss, FormatOptions::default(), meta_opts)
        .map_err(|e| Error::bad_input(what, format!("not a recognised audio file ({})", describe(&e))))?;
    let short_name = format.format_info().short_name;
    let container = Container::from_short_name(short_name)
        .ok_or_else(|| Error::bad_input(what, format!("the {short_name} container is not supported")))?;
    let track = format
        .default_track(TrackType::Audio)
        .ok_or_else(|| Error::bad_input(what, "contains no audio track"))?;
    let track_id = track.id;
    let stated_frames = track.num_frames;
    let params = track
        .codec_params
        .as_ref()
        .and_then(|p| p.audio())
        .ok_or_else(|| Error::bad_input(what, "audio track has no codec parameters"))?
        .clone();
    let mut decoder = symphonia::default::get_codecs()
        .make_audio_decoder(&params, &AudioDecoderOptions::default())
        .map_err(|e| Error::bad_input(what, format!("unsupported codec ({})", describe(&e))))?;

    let mut rate = params.sample_rate.unwrap_or(0);
    let mut channels = params.channels.as_ref().map(|c| c.count() as u16).unwrap_or(0);
    // The header's length is checked before decoding, so a file that states ten hours is
    // refused before a sample is decoded.
    if let (Some(n), true) = (stated_frames, rate > 0 && channels > 0) {
        limits.check(what, n, rate, channels, "the header says it is")?;
    }
    let tags = Tags::from_reader(format.as_mut());
    on_header(&StreamHeader { container, stated_frames, sample_rate: rate, channels, tags: tags.clone() });
    let mut scratch: Vec<f32> = Vec::new();
    let mut decode_errors = 0usize;
    let mut packets_ok = 0usize;
    let mut frames: u64 = 0;
    while max_packets.is_none_or(|m| packets_ok < m) {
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
                if packets_ok == 0 {
                    validate_format(what, rate, ch)?;
                }
                buf.copy_to_vec_interleaved(&mut scratch);
                let frames_after = frames + scratch.len() as u64 / ch as u64;
                limits.check(what, frames_after, rate, ch, "decoding found it at least")?;
                // Decoders can emit non-finite floats for corrupt float WAVs.
                for s in scratch.iter_mut() {
                    if !s.is_finite() {
                        *s = 0.0;
                    }
                }
                frames = frames_after;
                packets_ok += 1;
                sink(Chunk { sample_rate: rate, channels: ch, samples: &scratch })?;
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
    if frames == 0 {
        return Err(Error::bad_input(what, "contains no audio samples (zero-length)"));
    }
    Ok(StreamEnd { container, sample_rate: rate, channels, frames, stated_frames, tags })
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
