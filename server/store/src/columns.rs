//! A block of analysis frames as columns, compressed: how a song's frames are kept on disk
//! and in memory (about 0.1 KB a frame instead of about 2 KB as `ParamFrame`s with maps).
//!
//! Each field of [`ParamFrame`] is one column over the block's frames. Floats are kept
//! exactly (f32 and f64 bit patterns, split into byte planes so that zstd finds the slowly
//! changing high bytes), with two exceptions, quantised to the 8 bits Web Audio's analyser
//! gives a page (`getByteFrequencyData`, `getByteTimeDomainData`) because they are most of
//! the size: the 64 spectrum bands (0..1) as u8, each band's run over time delta-coded, and
//! the 128-point waveform (-1..1) as i8, delta-coded along the frame. Measured on the demo:
//! u16 bands took 105 bytes a frame, u8 with deltas 42; the waveform 95, with deltas 85. Strings and maps (mood label, preferred scenes, LFO names, parameter
//! names) are per-block tables with a u8 index per frame. A block is decoded whole and
//! read frame by frame ([`Block::frame`]); corrupt data is an error, never a panic.

use raybeat_core::frame::{Beat, Camera, Groups, Mood, Palette, ParamFrame, Visual, FRAME_VERSION};
use std::collections::BTreeMap;
use std::sync::Arc;

/// Version of this encoding; a stored block of another version is redone.
pub const BLOCK_FORMAT: u32 = 1;

/// Frames per block: 17 s at 60 fps, decoded in about a millisecond.
pub const BLOCK_FRAMES: usize = 1024;

/// zstd level: 3 is zstd's default, fast enough to run beside the analysis.
const ZSTD_LEVEL: i32 = 3;

/// The most distinct strings or maps one block's table may hold (an index is a u8).
const MAX_TABLE: usize = 255;

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CorruptBlock(pub String);

impl std::fmt::Display for CorruptBlock {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "corrupt frame block: {}", self.0)
    }
}

fn corrupt(why: impl Into<String>) -> CorruptBlock {
    CorruptBlock(why.into())
}

/// The scalar floats of a frame, in column order (everything that is one f32).
fn scalars(f: &ParamFrame) -> Vec<f32> {
    let mut v = Vec::with_capacity(SCALARS);
    v.extend(f.levels.as_array());
    v.extend(f.stereo);
    v.extend(f.hits.as_array());
    v.extend(f.hit_integrals.as_array());
    v.push(f.onset_strength);
    let b = &f.beat;
    v.extend([b.bpm, b.confidence, b.phase, b.bar_phase, b.pulse]);
    let m = &f.mood;
    v.extend([m.energy, m.valence, m.probs[0], m.probs[1], m.probs[2], m.blend]);
    let vis = &f.visual;
    v.extend(vis.color_shift);
    let p = &vis.palette;
    v.extend([p.base_hue, p.accent_hue, p.saturation, p.contrast, p.strength]);
    v.extend(p.fog_color);
    v.extend(p.glow_color);
    v.extend([vis.fog, vis.flight[0], vis.flight[1], vis.flight[2], vis.exposure, vis.bloom]);
    let c = &f.camera;
    v.extend(c.eye);
    v.extend(c.target);
    v.extend(c.up);
    v.push(c.fov_y);
    debug_assert_eq!(v.len(), SCALARS);
    v
}

const SCALARS: usize = 4 + 2 + 4 + 4 + 1 + 5 + 6 + 4 + 5 + 3 + 3 + 6 + 10;

fn set_scalars(f: &mut ParamFrame, s: &[f32]) {
    let mut it = s.iter().copied();
    let mut n = || it.next().unwrap_or(0.0);
    f.levels = Groups::from_array([n(), n(), n(), n()]);
    f.stereo = [n(), n()];
    f.hits = Groups::from_array([n(), n(), n(), n()]);
    f.hit_integrals = Groups::from_array([n(), n(), n(), n()]);
    f.onset_strength = n();
    let b = &mut f.beat;
    (b.bpm, b.confidence, b.phase, b.bar_phase, b.pulse) = (n(), n(), n(), n(), n());
    let m = &mut f.mood;
    (m.energy, m.valence) = (n(), n());
    m.probs = [n(), n(), n()];
    m.blend = n();
    let vis = &mut f.visual;
    vis.color_shift = [n(), n(), n(), n()];
    let p = &mut vis.palette;
    (p.base_hue, p.accent_hue, p.saturation, p.contrast, p.strength) = (n(), n(), n(), n(), n());
    p.fog_color = [n(), n(), n()];
    p.glow_color = [n(), n(), n()];
    vis.fog = n();
    vis.flight = [n(), n(), n()];
    (vis.exposure, vis.bloom) = (n(), n());
    let c = &mut f.camera;
    c.eye = [n(), n(), n()];
    c.target = [n(), n(), n()];
    c.up = [n(), n(), n()];
    c.fov_y = n();
}

/// A per-block table of distinct values with a u8 index per frame.
struct Table<T: PartialEq> {
    values: Vec<T>,
}

impl<T: PartialEq> Table<T> {
    fn new() -> Self {
        Table { values: Vec::new() }
    }
    fn index(&mut self, v: T) -> u8 {
        if let Some(i) = self.values.iter().position(|x| *x == v) {
            return i as u8;
        }
        // A block never holds more than MAX_TABLE distinct values: the encoder starts a new
        // block first (see `Encoder::fits`).
        self.values.push(v);
        (self.values.len() - 1) as u8
    }
    fn would_grow(&self, v: &T) -> bool {
        !self.values.contains(v)
    }
}

/// Builds one block from frames in order.
pub struct Encoder {
    first_index: u64,
    n: usize,
    time: Vec<f64>,
    index: Vec<u64>,
    beat_index: Vec<i64>,
    scalars: Vec<Vec<f32>>,
    bands: Vec<u8>,
    waveform: Vec<i8>,
    flags: Vec<u8>,
    config_id: Vec<u8>,
    label: (Table<String>, Vec<u8>),
    scene: (Table<String>, Vec<u8>),
    preferred: (Table<Vec<String>>, Vec<u8>),
    lfo_names: (Table<Vec<Arc<str>>>, Vec<u8>),
    lfo_values: Vec<f32>,
    param_names: (Table<Vec<String>>, Vec<u8>),
    param_values: Vec<f32>,
    onset_counts: Vec<u8>,
    onset_times: Vec<f64>,
    band_count: Option<usize>,
    wave_count: Option<usize>,
}

impl Default for Encoder {
    fn default() -> Self {
        Self::new()
    }
}

impl Encoder {
    pub fn new() -> Self {
        Encoder {
            first_index: 0,
            n: 0,
            time: Vec::new(),
            index: Vec::new(),
            beat_index: Vec::new(),
            scalars: vec![Vec::new(); SCALARS],
            bands: Vec::new(),
            waveform: Vec::new(),
            flags: Vec::new(),
            config_id: Vec::new(),
            label: (Table::new(), Vec::new()),
            scene: (Table::new(), Vec::new()),
            preferred: (Table::new(), Vec::new()),
            lfo_names: (Table::new(), Vec::new()),
            lfo_values: Vec::new(),
            param_names: (Table::new(), Vec::new()),
            param_values: Vec::new(),
            onset_counts: Vec::new(),
            onset_times: Vec::new(),
            band_count: None,
            wave_count: None,
        }
    }

    pub fn len(&self) -> usize {
        self.n
    }

    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Whether `f` can join this block (it is full at [`BLOCK_FRAMES`], when a table would
    /// overflow, or when the band or waveform length changes).
    pub fn fits(&self, f: &ParamFrame) -> bool {
        if self.n == 0 {
            return true;
        }
        let lfo: Vec<Arc<str>> = f.lfos.keys().cloned().collect();
        let params: Vec<String> = f.params.keys().cloned().collect();
        let grows = [
            self.label.0.would_grow(&f.mood.label),
            self.scene.0.would_grow(&f.scene),
            self.preferred.0.would_grow(&f.visual.preferred_scenes),
            self.lfo_names.0.would_grow(&lfo),
            self.param_names.0.would_grow(&params),
        ];
        let full_table = [self.label.0.values.len(), self.scene.0.values.len(), self.preferred.0.values.len(), self.lfo_names.0.values.len(), self.param_names.0.values.len()]
            .iter()
            .zip(grows)
            .any(|(len, g)| g && *len >= MAX_TABLE);
        self.n < BLOCK_FRAMES && !full_table && self.band_count == Some(f.bands.len()) && self.wave_count == Some(f.waveform.len()) && f.onset_times.len() <= u8::MAX as usize
    }

    /// Adds a frame; call [`fits`](Self::fits) first (a frame that does not fit is kept
    /// approximately: extra onset times beyond 255 are dropped).
    pub fn push(&mut self, f: &ParamFrame) {
        if self.n == 0 {
            self.first_index = f.index;
            self.band_count = Some(f.bands.len());
            self.wave_count = Some(f.waveform.len());
        }
        self.n += 1;
        self.time.push(f.time);
        self.index.push(f.index);
        self.beat_index.push(f.beat.index);
        for (col, v) in self.scalars.iter_mut().zip(scalars(f)) {
            col.push(v);
        }
        self.bands.extend(f.bands.iter().map(|&b| (b.clamp(0.0, 1.0) * 255.0).round() as u8));
        self.waveform.extend(f.waveform.iter().map(|&w| (w.clamp(-1.0, 1.0) * 127.0).round() as i8));
        let ch = &f.visual.channels;
        let bits = [f.onset, f.beat.on_beat, f.beat.locked, ch[0], ch[1], ch[2], ch[3]];
        self.flags.push(bits.iter().enumerate().fold(0u8, |acc, (i, &b)| acc | ((b as u8) << i)));
        self.config_id.push(f.mood.config_id);
        let i = self.label.0.index(f.mood.label.clone());
        self.label.1.push(i);
        let i = self.scene.0.index(f.scene.clone());
        self.scene.1.push(i);
        let i = self.preferred.0.index(f.visual.preferred_scenes.clone());
        self.preferred.1.push(i);
        let i = self.lfo_names.0.index(f.lfos.keys().cloned().collect());
        self.lfo_names.1.push(i);
        self.lfo_values.extend(f.lfos.values());
        let i = self.param_names.0.index(f.params.keys().cloned().collect());
        self.param_names.1.push(i);
        self.param_values.extend(f.params.values());
        let k = f.onset_times.len().min(u8::MAX as usize);
        self.onset_counts.push(k as u8);
        self.onset_times.extend(&f.onset_times[..k]);
    }

    /// The block, compressed; the encoder is empty again.
    pub fn finish(&mut self) -> StoredBlock {
        let mut w = Writer::default();
        w.u32(BLOCK_FORMAT);
        w.u64(self.first_index);
        w.u32(self.n as u32);
        w.u32(self.band_count.unwrap_or(0) as u32);
        w.u32(self.wave_count.unwrap_or(0) as u32);
        w.planes(&self.time.iter().flat_map(|t| t.to_le_bytes()).collect::<Vec<u8>>(), 8);
        w.planes(&self.index.iter().flat_map(|t| t.to_le_bytes()).collect::<Vec<u8>>(), 8);
        w.planes(&self.beat_index.iter().flat_map(|t| t.to_le_bytes()).collect::<Vec<u8>>(), 8);
        for col in &self.scalars {
            w.planes(&col.iter().flat_map(|t| t.to_le_bytes()).collect::<Vec<u8>>(), 4);
        }
        // Bands band-major (each band's run over the block), each run delta-coded in time.
        let nb = self.band_count.unwrap_or(0);
        let mut by_band = Vec::with_capacity(self.bands.len());
        for b in 0..nb {
            let mut prev = 0u8;
            for k in 0..self.n {
                let v = self.bands[k * nb + b];
                by_band.push(v.wrapping_sub(prev));
                prev = v;
            }
        }
        w.bytes(&by_band);
        // The waveform delta-coded along each frame (neighbouring points are close).
        let np = self.wave_count.unwrap_or(0).max(1);
        let mut deltas = Vec::with_capacity(self.waveform.len());
        for frame in self.waveform.chunks(np) {
            let mut prev = 0u8;
            for &x in frame {
                deltas.push((x as u8).wrapping_sub(prev));
                prev = x as u8;
            }
        }
        w.bytes(&deltas);
        w.bytes(&self.flags);
        w.bytes(&self.config_id);
        for (table, idx) in [&self.label, &self.scene] {
            w.u32(table.values.len() as u32);
            for s in &table.values {
                w.str(s);
            }
            w.bytes(idx);
        }
        w.string_lists(&self.preferred.0.values);
        w.bytes(&self.preferred.1);
        w.string_lists(&self.lfo_names.0.values);
        w.bytes(&self.lfo_names.1);
        w.planes(&self.lfo_values.iter().flat_map(|t| t.to_le_bytes()).collect::<Vec<u8>>(), 4);
        w.string_lists(&self.param_names.0.values);
        w.bytes(&self.param_names.1);
        w.planes(&self.param_values.iter().flat_map(|t| t.to_le_bytes()).collect::<Vec<u8>>(), 4);
        w.bytes(&self.onset_counts);
        w.planes(&self.onset_times.iter().flat_map(|t| t.to_le_bytes()).collect::<Vec<u8>>(), 8);
        let raw_len = w.buf.len();
        let data = zstd::bulk::compress(&w.buf, ZSTD_LEVEL).unwrap_or_default();
        let block = StoredBlock { first_index: self.first_index, frames: self.n as u32, raw_len: raw_len as u32, data };
        *self = Encoder::new();
        block
    }
}

/// One compressed block as stored.
#[derive(Debug, Clone, PartialEq)]
pub struct StoredBlock {
    pub first_index: u64,
    pub frames: u32,
    /// Uncompressed size (the decoder's allocation bound).
    pub raw_len: u32,
    pub data: Vec<u8>,
}

/// The largest uncompressed block accepted (a generous bound over BLOCK_FRAMES frames with
/// full tables), so a corrupt length cannot ask for gigabytes.
const MAX_RAW: usize = 64 << 20;

#[derive(Default)]
struct Writer {
    buf: Vec<u8>,
}

impl Writer {
    fn u32(&mut self, v: u32) {
        self.buf.extend(v.to_le_bytes());
    }
    fn u64(&mut self, v: u64) {
        self.buf.extend(v.to_le_bytes());
    }
    fn bytes(&mut self, b: &[u8]) {
        self.u32(b.len() as u32);
        self.buf.extend_from_slice(b);
    }
    fn str(&mut self, s: &str) {
        self.bytes(s.as_bytes());
    }
    /// A table of string lists (preferred scenes, LFO names, parameter names).
    fn string_lists<S: AsRef<str>>(&mut self, lists: &[Vec<S>]) {
        self.u32(lists.len() as u32);
        for list in lists {
            self.u32(list.len() as u32);
            for s in list {
                self.str(s.as_ref());
            }
        }
    }
    /// Little-endian values of `width` bytes, written byte plane by byte plane.
    fn planes(&mut self, b: &[u8], width: usize) {
        self.u32(b.len() as u32);
        for plane in 0..width {
            self.buf.extend(b.iter().skip(plane).step_by(width));
        }
    }
}

struct Reader<'a> {
    buf: &'a [u8],
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], CorruptBlock> {
        if n > self.buf.len() {
            return Err(corrupt("truncated"));
        }
        let (a, b) = self.buf.split_at(n);
        self.buf = b;
        Ok(a)
    }
    fn u32(&mut self) -> Result<u32, CorruptBlock> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().expect("4 bytes")))
    }
    fn u64(&mut self) -> Result<u64, CorruptBlock> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().expect("8 bytes")))
    }
    fn bytes(&mut self) -> Result<&'a [u8], CorruptBlock> {
        let n = self.u32()? as usize;
        self.take(n)
    }
    fn str(&mut self) -> Result<String, CorruptBlock> {
        String::from_utf8(self.bytes()?.to_vec()).map_err(|_| corrupt("a string is not UTF-8"))
    }
    fn planes(&mut self, width: usize) -> Result<Vec<u8>, CorruptBlock> {
        let n = self.u32()? as usize;
        if !n.is_multiple_of(width) {
            return Err(corrupt("a column's length is not a whole number of values"));
        }
        let src = self.take(n)?;
        let per = n / width;
        let mut out = vec![0u8; n];
        for plane in 0..width {
            for (k, &b) in src[plane * per..(plane + 1) * per].iter().enumerate() {
                out[k * width + plane] = b;
            }
        }
        Ok(out)
    }
    fn f32s(&mut self, expect: Option<usize>) -> Result<Vec<f32>, CorruptBlock> {
        let v: Vec<f32> = self.planes(4)?.chunks_exact(4).map(|c| f32::from_le_bytes(c.try_into().expect("4"))).collect();
        check_len(v.len(), expect)?;
        Ok(v)
    }
    fn f64s(&mut self, expect: Option<usize>) -> Result<Vec<f64>, CorruptBlock> {
        let v: Vec<f64> = self.planes(8)?.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().expect("8"))).collect();
        check_len(v.len(), expect)?;
        Ok(v)
    }
    fn string_lists(&mut self) -> Result<Vec<Vec<String>>, CorruptBlock> {
        let n = self.u32()? as usize;
        if n > MAX_TABLE {
            return Err(corrupt("table too long"));
        }
        (0..n)
            .map(|_| {
                let k = self.u32()? as usize;
                if k > self.buf.len() {
                    return Err(corrupt("list too long"));
                }
                (0..k).map(|_| self.str()).collect()
            })
            .collect()
    }
    fn strings(&mut self) -> Result<Vec<String>, CorruptBlock> {
        let n = self.u32()? as usize;
        if n > MAX_TABLE {
            return Err(corrupt("table too long"));
        }
        (0..n).map(|_| self.str()).collect()
    }
}

fn check_len(got: usize, expect: Option<usize>) -> Result<(), CorruptBlock> {
    match expect {
        Some(e) if e != got => Err(corrupt(format!("a column holds {got} values, not {e}"))),
        _ => Ok(()),
    }
}

/// A decoded block: columns in memory, frames built one at a time.
#[derive(Debug, Clone)]
pub struct Block {
    pub first_index: u64,
    n: usize,
    bands_per: usize,
    wave_per: usize,
    time: Vec<f64>,
    index: Vec<u64>,
    beat_index: Vec<i64>,
    scalars: Vec<Vec<f32>>,
    bands_by_band: Vec<u8>,
    waveform: Vec<i8>,
    flags: Vec<u8>,
    config_id: Vec<u8>,
    labels: Vec<String>,
    label_idx: Vec<u8>,
    scenes: Vec<String>,
    scene_idx: Vec<u8>,
    preferred: Vec<Vec<String>>,
    preferred_idx: Vec<u8>,
    lfo_names: Vec<Vec<Arc<str>>>,
    lfo_idx: Vec<u8>,
    /// Where frame k's LFO values start in `lfo_values` (and its parameter values, onsets).
    lfo_start: Vec<usize>,
    lfo_values: Vec<f32>,
    param_names: Vec<Vec<String>>,
    param_idx: Vec<u8>,
    param_start: Vec<usize>,
    param_values: Vec<f32>,
    onset_start: Vec<usize>,
    onset_times: Vec<f64>,
}

/// Undoes the delta coding of a run in place.
fn undelta(run: &mut [u8]) {
    let mut prev = 0u8;
    for v in run.iter_mut() {
        *v = v.wrapping_add(prev);
        prev = *v;
    }
}

fn index_col(r: &mut Reader, n: usize, table_len: usize) -> Result<Vec<u8>, CorruptBlock> {
    let idx = r.bytes()?.to_vec();
    check_len(idx.len(), Some(n))?;
    if idx.iter().any(|&i| i as usize >= table_len) {
        return Err(corrupt("an index points past its table"));
    }
    Ok(idx)
}

/// Offsets of each frame's run in a concatenated column, from the per-frame counts.
fn starts(counts: impl Iterator<Item = usize>, total: usize) -> Result<Vec<usize>, CorruptBlock> {
    let mut out = Vec::new();
    let mut at = 0usize;
    for c in counts {
        out.push(at);
        at += c;
    }
    out.push(at);
    if at != total {
        return Err(corrupt(format!("runs add up to {at} values, the column holds {total}")));
    }
    Ok(out)
}

impl Block {
    pub fn decode(stored: &StoredBlock) -> Result<Block, CorruptBlock> {
        let raw_len = stored.raw_len as usize;
        if raw_len > MAX_RAW {
            return Err(corrupt(format!("states {raw_len} bytes uncompressed")));
        }
        let raw = zstd::bulk::decompress(&stored.data, raw_len).map_err(|e| corrupt(format!("zstd: {e}")))?;
        let mut r = Reader { buf: &raw };
        if r.u32()? != BLOCK_FORMAT {
            return Err(corrupt("another block format"));
        }
        let first_index = r.u64()?;
        let n = r.u32()? as usize;
        if n > BLOCK_FRAMES {
            return Err(corrupt(format!("{n} frames in one block")));
        }
        let bands_per = r.u32()? as usize;
        let wave_per = r.u32()? as usize;
        let time = r.f64s(Some(n))?;
        let index: Vec<u64> = r.planes(8)?.chunks_exact(8).map(|c| u64::from_le_bytes(c.try_into().expect("8"))).collect();
        check_len(index.len(), Some(n))?;
        let beat_index: Vec<i64> = r.planes(8)?.chunks_exact(8).map(|c| i64::from_le_bytes(c.try_into().expect("8"))).collect();
        check_len(beat_index.len(), Some(n))?;
        let scalars = (0..SCALARS).map(|_| r.f32s(Some(n))).collect::<Result<Vec<_>, _>>()?;
        let mut bands_by_band = r.bytes()?.to_vec();
        check_len(bands_by_band.len(), Some(n * bands_per))?;
        for run in bands_by_band.chunks_mut(n.max(1)) {
            undelta(run);
        }
        let mut wave = r.bytes()?.to_vec();
        check_len(wave.len(), Some(n * wave_per))?;
        for frame in wave.chunks_mut(wave_per.max(1)) {
            undelta(frame);
        }
        let waveform: Vec<i8> = wave.into_iter().map(|b| b as i8).collect();
        let flags = r.bytes()?.to_vec();
        check_len(flags.len(), Some(n))?;
        let config_id = r.bytes()?.to_vec();
        check_len(config_id.len(), Some(n))?;
        let labels = r.strings()?;
        let label_idx = index_col(&mut r, n, labels.len())?;
        let scenes = r.strings()?;
        let scene_idx = index_col(&mut r, n, scenes.len())?;
        let preferred = r.string_lists()?;
        let preferred_idx = index_col(&mut r, n, preferred.len())?;
        let lfo_names: Vec<Vec<Arc<str>>> = r.string_lists()?.into_iter().map(|l| l.into_iter().map(Arc::from).collect()).collect();
        let lfo_idx = index_col(&mut r, n, lfo_names.len())?;
        let lfo_values = r.f32s(None)?;
        let lfo_start = starts(lfo_idx.iter().map(|&i| lfo_names[i as usize].len()), lfo_values.len())?;
        let param_names = r.string_lists()?;
        let param_idx = index_col(&mut r, n, param_names.len())?;
        let param_values = r.f32s(None)?;
        let param_start = starts(param_idx.iter().map(|&i| param_names[i as usize].len()), param_values.len())?;
        let onset_counts = r.bytes()?.to_vec();
        check_len(onset_counts.len(), Some(n))?;
        let onset_times = r.f64s(None)?;
        let onset_start = starts(onset_counts.iter().map(|&c| c as usize), onset_times.len())?;
        Ok(Block {
            first_index,
            n,
            bands_per,
            wave_per,
            time,
            index,
            beat_index,
            scalars,
            bands_by_band,
            waveform,
            flags,
            config_id,
            labels,
            label_idx,
            scenes,
            scene_idx,
            preferred,
            preferred_idx,
            lfo_names,
            lfo_idx,
            lfo_start,
            lfo_values,
            param_names,
            param_idx,
            param_start,
            param_values,
            onset_start,
            onset_times,
        })
    }

    pub fn len(&self) -> usize {
        self.n
    }

    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// The block's k-th frame (k < len).
    pub fn frame(&self, k: usize) -> ParamFrame {
        let k = k.min(self.n.saturating_sub(1));
        let mut f = ParamFrame { version: FRAME_VERSION, index: self.index[k], time: self.time[k], ..Default::default() };
        let s: Vec<f32> = self.scalars.iter().map(|c| c[k]).collect();
        f.beat = Beat { index: self.beat_index[k], ..Beat::default() };
        f.mood = Mood::default();
        f.visual = Visual { palette: Palette::default(), preferred_scenes: Vec::new(), ..Visual::default() };
        f.camera = Camera::default();
        set_scalars(&mut f, &s);
        f.bands = (0..self.bands_per).map(|b| self.bands_by_band[b * self.n + k] as f32 / 255.0).collect();
        f.waveform = self.waveform[k * self.wave_per..(k + 1) * self.wave_per].iter().map(|&w| w as f32 / 127.0).collect();
        let bit = |i: u8| self.flags[k] & (1 << i) != 0;
        f.onset = bit(0);
        f.beat.on_beat = bit(1);
        f.beat.locked = bit(2);
        f.visual.channels = [bit(3), bit(4), bit(5), bit(6)];
        f.mood.config_id = self.config_id[k];
        f.mood.label = self.labels[self.label_idx[k] as usize].clone();
        f.scene = self.scenes[self.scene_idx[k] as usize].clone();
        f.visual.preferred_scenes = self.preferred[self.preferred_idx[k] as usize].clone();
        let names = &self.lfo_names[self.lfo_idx[k] as usize];
        f.lfos = names.iter().cloned().zip(self.lfo_values[self.lfo_start[k]..self.lfo_start[k + 1]].iter().copied()).collect::<BTreeMap<_, _>>();
        let names = &self.param_names[self.param_idx[k] as usize];
        f.params = names.iter().cloned().zip(self.param_values[self.param_start[k]..self.param_start[k + 1]].iter().copied()).collect();
        f.onset_times = self.onset_times[self.onset_start[k]..self.onset_start[k + 1]].to_vec();
        f
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use raybeat_core::audio::{demo_song, AnalyzerConfig};

    fn demo_frames(seconds: f64) -> Vec<ParamFrame> {
        let part = demo_song().audio.first_seconds(seconds);
        raybeat_core::analyze_song(&part, &AnalyzerConfig::default(), &mut |_| {}).unwrap().analysis.frames
    }

    fn encode(frames: &[ParamFrame]) -> Vec<StoredBlock> {
        let mut enc = Encoder::new();
        let mut out = Vec::new();
        for f in frames {
            if !enc.fits(f) {
                out.push(enc.finish());
            }
            enc.push(f);
        }
        out.push(enc.finish());
        out
    }

    #[test]
    fn frames_come_back_exact_but_for_the_quantised_bands_and_waveform() {
        let mut frames = demo_frames(24.0);
        // The rig's fields too (empty in an analysis), so every column is exercised.
        frames[5].scene = "menger".into();
        frames[5].params.insert("fold".into(), 0.25);
        frames[6].onset_times = vec![0.1, 0.2, 0.3];
        let blocks = encode(&frames);
        assert_eq!(blocks.len(), frames.len().div_ceil(BLOCK_FRAMES));
        let mut k = 0;
        for b in &blocks {
            let block = Block::decode(b).unwrap();
            for i in 0..block.len() {
                let (got, want) = (block.frame(i), &frames[k]);
                for (a, b) in got.bands.iter().zip(&want.bands) {
                    assert!((a - b.clamp(0.0, 1.0)).abs() <= 0.5 / 255.0 + 1e-6, "band {a} vs {b}");
                }
                for (a, b) in got.waveform.iter().zip(&want.waveform) {
                    assert!((a - b.clamp(-1.0, 1.0)).abs() <= 0.5 / 127.0 + 1e-6, "waveform {a} vs {b}");
                }
                let mut exact = got.clone();
                exact.bands = want.bands.clone();
                exact.waveform = want.waveform.clone();
                assert_eq!(&exact, want, "frame {k}");
                k += 1;
            }
        }
        assert_eq!(k, frames.len());
        assert!(frames.iter().any(|f| f.mood.label != "unknown") && frames.iter().any(|f| f.beat.on_beat) && frames.iter().any(|f| !f.lfos.is_empty()));
    }

    #[test]
    fn a_block_is_small() {
        let frames = demo_frames(20.0);
        let blocks = encode(&frames);
        let bytes: usize = blocks.iter().map(|b| b.data.len()).sum();
        let per_frame = bytes as f64 / frames.len() as f64;
        // 64 u8 bands + 128 i8 waveform points + 42 f32 scalars + 9 LFOs are 396 bytes raw.
        assert!(per_frame < 230.0, "{per_frame:.0} bytes a frame");
    }

    #[test]
    fn corrupt_blocks_are_errors_never_panics() {
        let frames = demo_frames(4.0);
        let good = encode(&frames).remove(0);
        let raw = zstd::bulk::decompress(&good.data, good.raw_len as usize).unwrap();
        let mut rng = 0x9e3779b97f4a7c15u64;
        let mut next = || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            rng
        };
        let mut errors = 0;
        for trial in 0..400 {
            let mut bytes = raw.clone();
            if trial % 2 == 0 {
                bytes.truncate((next() as usize) % raw.len());
            } else {
                for _ in 0..4 {
                    let i = (next() as usize) % bytes.len();
                    bytes[i] ^= 1 << (next() % 8);
                }
            }
            let stored = StoredBlock { first_index: 0, frames: good.frames, raw_len: bytes.len() as u32, data: zstd::bulk::compress(&bytes, 1).unwrap() };
            match Block::decode(&stored) {
                Ok(b) => {
                    for i in 0..b.len() {
                        let _ = b.frame(i);
                    }
                }
                Err(_) => errors += 1,
            }
        }
        assert!(errors > 200, "only {errors} of 400 damaged blocks were refused");
        let lying = StoredBlock { raw_len: u32::MAX, ..good.clone() };
        assert!(Block::decode(&lying).is_err());
        let garbage = StoredBlock { data: vec![1, 2, 3], ..good };
        assert!(Block::decode(&garbage).is_err());
    }
}

