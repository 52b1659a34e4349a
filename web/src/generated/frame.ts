// Generated from server/core/src/frame.rs and rig/mod.rs (ts-rs) by `BLESS=1 cargo test -p raybeat-core frame_typescript`; do not edit.

/** Version of the serialised frame layout. */
export const FRAME_VERSION = 1;
/** Spectrum bands in every frame. */
export const NUM_BANDS = 64;
/** Points of the downsampled waveform. */
export const WAVEFORM_POINTS = 128;

/**
 * The four band groups used by level and transient envelopes.
 */
export type Groups = {
/**
 * 20-150 Hz
 */
bass: number,
/**
 * 150-2000 Hz
 */
mid: number,
/**
 * 2-16 kHz
 */
high: number,
/**
 * the whole spectrum
 */
all: number, };

/**
 * Tempo and the tracked beat clock.
 */
export type Beat = {
/**
 * Current tempo estimate in beats per minute (60-200), or the locked tempo.
 */
bpm: number,
/**
 * Confidence of the tempo estimate, 0..1.
 */
confidence: number,
/**
 * Position inside the current beat, 0..1 (0 = on the beat).
 */
phase: number,
/**
 * Position inside the current bar, 0..1 (a bar is the tracked metre's 2, 3 or 4 beats).
 */
bar_phase: number,
/**
 * Index of the current beat since the start of tracking (-1 before the first beat).
 */
index: number,
/**
 * 1.0 on the frame a beat falls in, decaying towards 0 until the next.
 */
pulse: number,
/**
 * True on the one frame whose interval contains a beat.
 */
on_beat: boolean,
/**
 * True when the BPM was locked by the user rather than estimated.
 */
locked: boolean, };

/**
 * Mood as heard in the audio (see `mood/`).
 */
export type Mood = {
/**
 * "happy", "sad" or "angry" ("unknown" until enough audio was heard).
 */
label: string, energy: number, valence: number,
/**
 * Probabilities for [happy, sad, angry].
 */
probs: [number, number, number],
/**
 * Which of the six visual configurations is active (0..6).
 */
config_id: number,
/**
 * Blend weight 0..1 from the previous configuration towards `config_id`.
 */
blend: number, };

/**
 * A mood's colour grade for the WebGPU renderer (the FPGA keeps its channel enables and
 * colour shifts: that is its 3-bit hardware). The material stage moves every surface, sky
 * and emission colour onto a two-hue gradient (`base_hue` to `accent_hue`, following the
 * scene's own hue so its patterns stay) at `saturation`; the post stage applies `contrast`
 * and tints fog and glow. `strength` 0 leaves the scene's own colours (no mood heard).
 */
export type Palette = {
/**
 * Hue of the main surfaces, in turns (0 red, 1/3 green, 2/3 blue).
 */
base_hue: number,
/**
 * Hue of the scene's secondary colours, in turns.
 */
accent_hue: number,
/**
 * Saturation multiplier of the graded colours (1 = the scene's own).
 */
saturation: number,
/**
 * Contrast of the final image about mid grey (1 = unchanged).
 */
contrast: number,
/**
 * Fog colour, linear RGB (mixed over the scene's by `strength`).
 */
fog_color: [number, number, number],
/**
 * Near-miss glow colour, linear RGB (mixed over the scene's by `strength`).
 */
glow_color: [number, number, number],
/**
 * 0 = the scene's own colours, 1 = the full grade.
 */
strength: number, };

/**
 * The visual configuration chosen by mood x energy (one of six), as the FPGA source used it
 * and extended for the WebGPU renderer. Filled by `mood/`, read by the page, the headless
 * renderer and the FPGA driver. Values are already blended between the previous and the
 * target configuration (`Mood::config_id`, `Mood::blend`).
 */
export type Visual = {
/**
 * Depth-band shifts per channel R, G, B and fog (powers of two on the FPGA).
 */
color_shift: [number, number, number, number],
/**
 * Channel enables R, G, B, fog: the FPGA's colour path only (the WebGPU renderer
 * grades with `palette` instead; a channel kill there destroys the image).
 */
channels: [boolean, boolean, boolean, boolean],
/**
 * The colour grade of the WebGPU renderer.
 */
palette: Palette,
/**
 * Fog density multiplier for the WebGPU renderer.
 */
fog: number,
/**
 * Camera flight: speed, turn, rate.
 */
flight: [number, number, number],
/**
 * Tone-mapping exposure and bloom intensity.
 */
exposure: number, bloom: number,
/**
 * Scenes this configuration prefers (catalog names).
 */
preferred_scenes: Array<string>, };

/**
 * Camera resolved by the rig for this frame (world units, radians).
 */
export type Camera = { eye: [number, number, number], target: [number, number, number], up: [number, number, number],
/**
 * Vertical field of view in radians.
 */
fov_y: number, };

/**
 * One analysis frame.
 */
export type ParamFrame = {
/**
 * Layout version, always [`FRAME_VERSION`] when produced by this build.
 */
version: number,
/**
 * Frame index since the start of the stream.
 */
index: number,
/**
 * Song time in seconds at the start of this frame's interval: frame k's `time` is
 * `k / fps`, so the frame for song time t is at index `floor(t * fps)`.
 */
time: number,
/**
 * 64 log-spaced bands 20 Hz-16 kHz, 0..1 (mapping in docs/frame.md).
 */
bands: Array<number>,
/**
 * Downsampled waveform (peak-preserving), -1..1.
 */
waveform: Array<number>,
/**
 * Smoothed RMS level envelopes per band group, 0..1.
 */
levels: Groups,
/**
 * Left and right channel levels (equal for mono), 0..1.
 */
stereo: [number, number],
/**
 * Transient ("hit") output envelopes per band group, 0..1.
 */
hits: Groups,
/**
 * Running integrals of the hit envelopes, in hit-seconds.
 */
hit_integrals: Groups,
/**
 * True when an onset was detected in this frame's interval.
 */
onset: boolean,
/**
 * Onset strength (rectified spectral flux above threshold), >= 0.
 */
onset_strength: number,
/**
 * True time in seconds of the onsets reported in this frame (usually 0 or 1 entries).
 */
onset_times: Array<number>, beat: Beat,
/**
 * Named LFO and sequencer outputs, on the tracked beat clock. The names are shared
 * (`Arc<str>`): every frame's map holds the same names, and cloning a `String` per name
 * per frame was 1.5% of the analysis's instructions (serialised as plain strings).
 */
lfos: { [key in string]: number }, mood: Mood,
/**
 * Visual configuration from the mood (palette, fog, flight, exposure, bloom).
 */
visual: Visual,
/**
 * Active scene name (catalog key); empty when no scene has been resolved yet.
 */
scene: string,
/**
 * Camera resolved by the rig.
 */
camera: Camera,
/**
 * Resolved scene parameters after the rig and user overrides (name -> value).
 */
params: { [key in string]: number }, };

/**
 * One parameter's driver: value = offset + gain * signal(source), smoothed with time
 * constant `smoothing_s` seconds, clamped to [min, max] and to the parameter's range.
 */
export type Mapping = { param: string,
/**
 * "hits.bass", "levels.mid", "beat.phase", "beat.pulse", "beat.bar_phase",
 * `"lfo:<name>"`, `"hit_integrals.all"`, `"band:<n>"`, "time", "const", ... (see [`Source`]).
 */
source: string, gain: number, offset: number, min: number, max: number, smoothing_s: number, };
