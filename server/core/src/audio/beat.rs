//! Causal beat tracker: predicts the next beat from the phase of recent onsets and emits it
//! when the clock reaches it, so beats are reported on time rather than after the fact.
//!
//! Each onset hop, for the current period `P` (from [`super::tempo_induction`] or the user's lock) the
//! tracker scores every candidate position `j` of the latest beat within the last period by
//! `sum_k decay^k * oss(j - k P)` over the last `profile_beats` beats (fractional positions
//! interpolated), smooths the scores circularly, and takes the best as the anchor of a beat
//! grid. The next beat is the first grid point at least half a period after the previous
//! beat on the grid, at least [`MIN_GAP`] of a period after the moment the previous beat was
//! emitted, and at most [`MAX_LATE`] of a period before the clock; it is emitted in the hop
//! where the playback clock passes it, stamped with the grid time. Where the last beats hold
//! no onsets (a quiet passage, a break) the grid free-runs from the last beat at the last
//! good tempo.

use serde::{Deserialize, Serialize};

/// The closest two beats may follow each other, as a fraction of the period followed when the
/// later one is placed, counted from the moment the earlier one was emitted (its pulse): so
/// both the beat times and the pulses the frames carry are this far apart. The grid's own
/// rule (half a period after the last beat on the grid) keeps beats this far apart on an
/// unmoved grid with beats emitted on time; this floor binds where it does not:
/// * after [`BeatTracker::shift_grid`] moves the grid reference back, the moved grid could
///   land on (or a hair before) the beat just emitted;
/// * after a beat emitted late (a grid correction or a tempo change put it behind the
///   clock), the next grid point could fall due a few milliseconds after it, a second pulse.
///
/// Below 0.5, so that the moved grid's first point, half a period after the last beat, is
/// still let through when the tempo estimate has crept up a little since (at 0.5 exactly,
/// rounding alone could push that beat a whole period later).
pub const MIN_GAP: f64 = 0.4;

/// How far behind the clock, as a fraction of the period, a grid point may still be emitted
/// as a beat. A grid correction or a tempo change can move the next grid point well into the
/// past; emitted then, its pulse would come that late, and the next point, due a moment
/// later, would be held back by [`MIN_GAP`]: the beat in time would give way to the stale
/// one. A quarter period is where a late pulse falls nearer the off-beat eighth note than its
/// own beat. On the ten rendered songs, the Amen loop and the demo (2075 beats) one beat is
/// emitted 0.235 of a period late and 99.9% of them under 8 ms late: this bound moves none.
pub const MAX_LATE: f64 = 0.25;

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct BeatConfig {
    /// How many past beats vote on the phase.
    pub profile_beats: usize,
    /// Weight of each older beat relative to the next newer one.
    pub decay: f32,
    /// Phase inertia, 0..1: a candidate anchor that is half a period away from the grid the
    /// tracker follows has its score multiplied by `1 - continuity` (Gaussian in between,
    /// width `continuity_width` periods). The grid then moves with small corrections but only
    /// jumps to another phase (the off-beat, say) when that phase is clearly stronger, which
    /// keeps a syncopated passage from flipping the beat back and forth. 0 = no inertia.
    pub continuity: f32,
    pub continuity_width: f32,
    /// The phase profile is recomputed every this many onset hops (8: ~46 ms at 44.1 kHz with
    /// the default 5.8 ms hop, six or more refreshes per beat up to 200 BPM; 4 gave the same
    /// scores on the ten songs, at the 5.8 ms and at the 11.6 ms hop).
    pub anchor_every_hops: u32,
    /// Weight of the bass band's flux ([`super::onset::FluxStep::bass`]) added to the
    /// broadband flux in the phase profile (the tempo reads the broadband flux alone). 0 =
    /// broadband only.
    pub bass_weight: f32,
    /// Weight of the whitened flux ([`super::onset::FluxStep::white`]) added to the
    /// broadband flux that the tempo and the phase profile read: soft attacks (a choir, bowed
    /// strings) barely move the plain flux. 0 = plain flux only.
    pub white_weight: f32,
    /// The phase profile names an anchor only where its best candidate scores this many
    /// times the mean over the period (below, the grid free-runs from its last beat, and
    /// before a first anchor there are no beats).
    pub anchor_contrast: f32,
    /// Weight of the eighth notes between the beats in the phase profile: a candidate phase
    /// also scores the onsets half a period after it. A phase a sixteenth off the beat (a
    /// bass and kick that push every beat by a sixteenth) then meets the sixteenths between
    /// the eighths, usually the weakest positions, while the beat meets the off-beat eighths;
    /// the beat and its off-beat still rank as before (each gets the other's onsets at this
    /// weight). 0 = beats only.
    pub half_weight: f32,
}

impl Default for BeatConfig {
    fn default() -> Self {
        BeatConfig { profile_beats: 16, decay: 0.9, continuity: 0.7, continuity_width: 0.1, anchor_every_hops: 8, bass_weight: 0.0, white_weight: 0.0, anchor_contrast: 1.15, half_weight: 0.0 }
    }
}

pub struct BeatTracker {
    cfg: BeatConfig,
    hop_s: f64,
    offset_s: f64,
    /// Ring of the OSS (a power of two long), stored twice (`oss[i] == oss[i + len]`), so
    /// that any run of positions in the ring is one contiguous slice.
    oss: Vec<f32>,
    len: usize,
    n: u64,
    scores: Vec<f64>,
    anchor: Option<f64>,
    since_update: u32,
    smoothed: Vec<f64>,
    /// Time of the last emitted beat.
    pub last_beat: Option<f64>,
    /// Clock time (`now`) of the hop that emitted it: its pulse.
    emitted_at: Option<f64>,
    /// Where the followed grid puts the last beat: the beat emitted, or where
    /// [`Self::shift_grid`] moved it. The grid's phase and its next point are reckoned from
    /// here; the spacing of the emitted beats from [`Self::last_beat`].
    grid_beat: Option<f64>,
    /// Period in seconds of the grid currently followed.
    pub period_s: f64,
    /// The beat is the other half of the period from where the onset profile's best phase
    /// is ([`Self::flip_phase`]): the profile is read half a period back.
    flipped: bool,
}

impl BeatTracker {
    /// `hop_s`: seconds per OSS value; `offset_s`: true time of OSS value `j` is
    /// `(j + 1) * hop_s - offset_s`.
    pub fn new(hop_s: f64, offset_s: f64, max_period_s: f64, cfg: BeatConfig) -> Self {
        let need = ((cfg.profile_beats as f64 + 1.0) * max_period_s / hop_s).ceil() as usize + 4;
        let max_p = (max_period_s / hop_s).ceil() as usize + 2;
        BeatTracker {
            cfg,
            hop_s,
            offset_s,
            oss: vec![0.0; 2 * need.next_power_of_two()],
            len: need.next_power_of_two(),
            n: 0,
            scores: Vec::with_capacity(max_p),
            anchor: None,
            since_update: 0,
            smoothed: Vec::with_capacity(max_p),
            last_beat: None,
            emitted_at: None,
            grid_beat: None,
            period_s: 0.5,
            flipped: false,
        }
    }

    fn time_of(&self, j: f64) -> f64 {
        (j + 1.0) * self.hop_s - self.offset_s
    }

    /// Feeds one OSS value; `now` is the playback time at the end of this hop, `bpm` the tempo
    /// to follow (None: no tempo yet, no beats). Returns the time of a beat emitted now.
    pub fn step(&mut self, oss: f32, now: f64, bpm: Option<f32>) -> Option<f64> {
        let m = self.len - 1;
        self.oss[(self.n as usize) & m] = oss;
        self.oss[((self.n as usize) & m) + self.len] = oss;
        self.n += 1;
        let bpm = bpm? as f64;
        let period = 60.0 / bpm;
        // a new metrical level (the tempo doubled or halved): which half is the beat is
        // for the caller's cue to find again on the new grid
        if (period / self.period_s).ln().abs() > 1.25f64.ln() {
            self.flipped = false;
        }
        self.period_s = period;
        // The phase profile costs ~P x profile_beats reads: refresh it every few hops and
        // check the cached grid against the clock on every hop.
        self.since_update += 1;
        if self.since_update >= self.cfg.anchor_every_hops.max(1) {
            self.since_update = 0;
            self.anchor = self.find_anchor(period / self.hop_s);
        }
        // The earliest time the next beat may have: after the pulse of the last one by
        // MIN_GAP and not more than MAX_LATE behind the clock; the first beat only from
        // this hop on.
        let floor = match self.emitted_at {
            Some(e) => (e + MIN_GAP * period).max(now - MAX_LATE * period),
            None => now - self.hop_s,
        };
        // The first point of the grid (the onset profile's anchor, else the last beat's grid
        // free-running) at least half a period after the last beat on the grid and not
        // under the floor.
        let (origin, after) = match (self.anchor, self.grid_beat) {
            (Some(anchor), Some(gb)) => (anchor, (gb + 0.5 * period).max(floor)),
            (Some(anchor), None) => (anchor, floor),
            (None, Some(gb)) => (gb, (gb + 0.5 * period).max(floor)),
            (None, None) => return None,
        };
        let mut cand = origin + ((after - origin) / period).ceil() * period;
        // the ceil's rounding can leave the point a hair under a floor that binds
        if self.emitted_at.is_some() {
            while cand < floor {
                cand += period;
            }
        }
        if cand <= now {
            self.last_beat = Some(cand);
            self.emitted_at = Some(now);
            self.grid_beat = Some(cand);
            return Some(cand);
        }
        None
    }

    /// Moves the followed grid by `by_s` (the harmonic cue's half-period phase correction,
    /// [`super::harmony`]): the next beat falls on the moved grid, and the phase inertia then
    /// holds the grid there against the onset profile's pull back to the other phase.
    ///
    /// Only the grid moves: the beat already emitted stays where it was, and the next beat
    /// keeps at least [`MIN_GAP`] of a period from it (moved back by a whole followed period,
    /// which is what half an undoubled period is when the clock follows the doubled tempo,
    /// the grid's next point is the beat just emitted).
    pub fn shift_grid(&mut self, by_s: f64) {
        if let Some(gb) = self.grid_beat {
            let moved = gb + by_s;
            self.grid_beat = Some(moved);
            self.anchor = Some(moved);
        }
    }

    /// The onset profile's best phase is the off-beat (the bass band's vote,
    /// [`super::bass_phase`]): from now on the profile is read half a period back, so that
    /// its best phase lands on the beat, and the grid moves there now. A second call undoes
    /// it. Unlike [`Self::shift_grid`], which only moves the grid and leaves the phase inertia
    /// to hold it, this holds against an off-beat accent of any strength.
    pub fn flip_phase(&mut self) {
        self.flipped = !self.flipped;
        self.shift_grid(-0.5 * self.period_s);
    }

    /// Time of the most recent beat according to the phase profile, or None where the last
    /// beats hold no onset evidence.
    fn find_anchor(&mut self, p: f64) -> Option<f64> {
        let newest = (self.n - 1) as f64;
        let cands = (p.ceil() as usize).max(3);
        self.scores.clear();
        // scores[q] = sum_k decay^k (oss(newest - q - k p) + half_weight oss(newest - q - (k + 1/2) p))
        self.scores.resize(cands, 0.0);
        self.scores.iter_mut().for_each(|s| *s = 0.0);
        let oldest = self.n.saturating_sub(self.len as u64) as i64;
        let mut w = 1.0f64;
        let half = self.cfg.half_weight as f64;
        let back = if self.flipped { 0.5 * p } else { 0.0 };
        for k in 0..self.cfg.profile_beats {
            let base = newest - k as f64 * p - back;
            add_profile(&mut self.scores, &self.oss, self.len, self.n, oldest, base, w);
            if half > 0.0 {
                // the eighth note between this beat and the one before it
                add_profile(&mut self.scores, &self.oss, self.len, self.n, oldest, base - 0.5 * p, half * w);
            }
            w *= self.cfg.decay as f64;
        }
        // Circular [1 2 1] smoothing: the candidates wrap around one period.
        self.smoothed.clear();
        // Where the followed grid puts the latest beat, as a candidate index (fractional).
        let t_newest = self.time_of(newest);
        let grid_q = self.grid_beat.map(|gb| (t_newest - gb).rem_euclid(p * self.hop_s) / self.hop_s);
        let (c, w) = (self.cfg.continuity as f64, self.cfg.continuity_width as f64);
        for q in 0..cands {
            // circular neighbours without a divide each
            let a = self.scores[if q == 0 { cands - 1 } else { q - 1 }];
            let b = self.scores[if q + 1 == cands { 0 } else { q + 1 }];
            let mut s = a + 2.0 * self.scores[q] + b;
            if let (Some(g), true) = (grid_q, c > 0.0) {
                // circular distance in periods between this candidate and the grid
                // x - floor(x): rem_euclid(1.0)'s value without its fmod call (the same real
                // number rounded once; only a zero's sign can differ, and d only enters squared)
                let x = (q as f64 - g) / p;
                let d = x - x.floor();
                let d = d.min(1.0 - d);
                s *= 1.0 - c * (1.0 - (-0.5 * (d / w).powi(2)).exp());
            }
            self.smoothed.push(s);
        }
        let (mut best_q, mut best) = (0usize, f64::MIN);
        let mut mean = 0.0;
        for (q, &s) in self.smoothed.iter().enumerate() {
            mean += s;
            if s > best {
                best = s;
                best_q = q;
            }
        }
        mean /= cands as f64;
        if !(best > 1e-6 && best > self.cfg.anchor_contrast as f64 * mean) {
            return None;
        }
        // Sub-hop refinement of the anchor by a parabola through the neighbours.
        let l = self.smoothed[(best_q + 1) % cands];
        let r = self.smoothed[(best_q + cands - 1) % cands];
        let den = l - 2.0 * best + r;
        let delta = if den.abs() > 1e-12 { (0.5 * (r - l) / den).clamp(-0.5, 0.5) } else { 0.0 };
        // Larger q is older: +delta along q means earlier in time.
        Some(self.time_of(newest - best_q as f64 - delta))
    }
}

/// Adds `w * oss(base - q)` to `scores[q]` for every candidate q (fractional positions
/// interpolated; zero outside the history, no neighbour past the newest value). For a given
/// base every candidate reads at the same fractional offset, so the interpolation weights are
/// computed once and the inner loop walks the ring (this loop was 11% of the analysis profile).
fn add_profile(scores: &mut [f64], oss: &[f32], len: usize, n: u64, oldest: i64, base: f64, w: f64) {
    let cands = scores.len();
    let m = len - 1;
    let i0 = base.floor();
    let f = (base - i0) as f32;
    let i0 = i0 as i64;
    // candidate q reads positions i0 - q and i0 - q + 1
    let lo = i0 - (cands as i64 - 1);
    let start = (lo.max(0) as usize) & m;
    let run = oss.get(start..start + cands + 1).filter(|_| lo >= oldest.max(0) && i0 + 1 < n as i64);
    if let Some(run) = run {
        // all inside the history: one contiguous run of the ring, newest candidate last
        for (s, x) in scores.iter_mut().zip(run.windows(2).rev()) {
            let v = x[0] * (1.0 - f) + x[1] * f;
            *s += w * v as f64;
        }
    } else {
        for (q, s) in scores.iter_mut().enumerate() {
            let i = i0 - q as i64;
            let v = if i < oldest || i < 0 {
                0.0
            } else if i + 1 >= n as i64 {
                if i + 1 == n as i64 { oss[(i as usize) & m] } else { 0.0 }
            } else {
                oss[(i as usize) & m] * (1.0 - f) + oss[(i as usize + 1) & m] * f
            };
            *s += w * v as f64;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    const HOP_S: f64 = 256.0 / 44_100.0;

    /// Steps the tracker over `hops` hops of `oss(hop)` at `bpm(hop)`, calling `shift(hop,
    /// tracker)` after every emitted beat, and checks every beat against the one before: later,
    /// and at least 0.4 of the period the tracker followed when it placed the beat after the
    /// hop that emitted the one before (its pulse), and emitted at most a quarter period late.
    /// Returns the beats.
    fn run(
        t: &mut BeatTracker,
        hops: u64,
        oss: impl Fn(u64) -> f32,
        bpm: impl Fn(u64) -> Option<f32>,
        mut shift: impl FnMut(u64, &mut BeatTracker),
    ) -> Vec<f64> {
        let mut beats: Vec<f64> = Vec::new();
        let mut pulse: Option<f64> = None;
        for h in 0..hops {
            let now = (h + 1) as f64 * HOP_S;
            if let Some(b) = t.step(oss(h), now, bpm(h)) {
                let p = t.period_s;
                assert!(b <= now, "beat {b} placed in the future at {now}");
                assert!(now - b <= 0.25 * p + 1e-9, "beat {b:.4} emitted at {now:.4}, over a quarter period {p:.4} late");
                if let (Some(&prev), Some(e)) = (beats.last(), pulse) {
                    assert!(b > prev, "beat {b:.4} after {prev:.4}");
                    assert!(b - e >= 0.4 * p, "beat {b:.4} only {:.5} s after the pulse of {prev:.4} at {e:.4} (period {p:.4})", b - e);
                }
                beats.push(b);
                pulse = Some(now);
                shift(h, t);
            }
        }
        beats
    }

    /// A pulse on the hop nearest every multiple of `period_s`.
    fn pulses(period_s: f64) -> impl Fn(u64) -> f32 {
        move |h| {
            let t = h as f64 * HOP_S;
            let k = (t / period_s).round();
            if (t - k * period_s).abs() < 0.5 * HOP_S { 1.0 } else { 0.0 }
        }
    }

    /// A groove whose loudest attack is the sixteenth before each beat (a pushed bass and
    /// kick): beat 1.0, off-beat eighth 0.8, the push 1.2, nothing on the sixteenth after the
    /// beat. Beats alone follow the push; with the eighths at half weight the beat scores
    /// 1.0 + 0.5 x 0.8 = 1.4 against the push's 1.2 + 0.5 x 0 and the off-beat's 0.8 + 0.5.
    #[test]
    fn the_eighths_in_the_phase_profile_move_the_beat_off_a_louder_push() {
        let period = 0.5;
        let groove = move |h: u64| {
            let x = (h as f64 * HOP_S / period).rem_euclid(1.0);
            let near = |p: f64| ((x - p + 0.5).rem_euclid(1.0) - 0.5).abs() * period < 0.5 * HOP_S;
            if near(0.0) { 1.0 } else if near(0.5) { 0.8 } else if near(0.75) { 1.2 } else { 0.0 }
        };
        let phase_of = |half_weight: f32| {
            let cfg = BeatConfig { half_weight, ..Default::default() };
            let mut t = BeatTracker::new(HOP_S, 0.0, 1.0, cfg);
            let beats = run(&mut t, (20.0 / HOP_S) as u64, groove, |_| Some(120.0), |_, _| {});
            let last = *beats.last().expect("beats");
            (last / period).rem_euclid(1.0)
        };
        let circ = |a: f64, b: f64| ((a - b + 0.5).rem_euclid(1.0) - 0.5).abs();
        let (plain, eighths) = (phase_of(0.0), phase_of(0.5));
        assert!(circ(plain, 0.75) < 0.03, "beats alone: phase {plain:.3} (the push is at 0.75)");
        assert!(circ(eighths, 0.0) < 0.03, "with the eighths: phase {eighths:.3} (the beat is at 0)");
    }

    #[test]
    fn a_grid_moved_back_by_a_whole_followed_period_does_not_emit_the_last_beat_again() {
        // The analyzer moves the grid back by half the undoubled period when the harmonic cue
        // says the beat is off phase; when the clock then follows the doubled tempo, that is
        // one whole followed period, and the moved grid's next point is the beat just emitted.
        // Measured from the moved time, "half a period after the last beat" let that beat out
        // again (a beat list going back by under a millisecond, a pulse firing twice).
        let period = 0.34;
        let mut t = BeatTracker::new(HOP_S, 0.0, 2.0, BeatConfig::default());
        let mut shifted = false;
        let beats = run(&mut t, (30.0 / HOP_S) as u64, pulses(period), |_| Some((60.0 / period) as f32), |h, t| {
            if !shifted && h as f64 * HOP_S > 10.0 {
                shifted = true;
                t.shift_grid(-period);
            }
        });
        assert!(shifted);
        // one beat per pulse throughout: the shift neither repeated a beat nor lost one
        let after: Vec<f64> = beats.iter().copied().filter(|b| *b > 10.0 && *b < 29.0).collect();
        assert!(((after.len() as f64) - 19.0 / period).abs() <= 1.0, "{} beats in 19 s", after.len());
    }

    #[test]
    fn a_tempo_doubling_under_the_clock_fires_no_second_pulse_and_drops_the_stale_beat() {
        // Pulses every 0.32 s followed at half that tempo (every other pulse) until the
        // clock switches to the pulses' own tempo. The new grid's point between the last
        // beat and the next is then up to a period in the past: emitted, it pulsed a period
        // late and the next point followed it within a few milliseconds (two pulses, 5.8 ms
        // apart, on an eighth-note groove whose tempo estimate left the octave it doubled).
        let period = 0.32;
        for j in 0..14 {
            let switch = ((10.0 + j as f64 * period / 7.0) / HOP_S) as u64;
            let mut t = BeatTracker::new(HOP_S, 0.0, 2.0, BeatConfig::default());
            let bpm = |h: u64| Some((60.0 / if h < switch { 2.0 * period } else { period }) as f32);
            let beats = run(&mut t, (20.0 / HOP_S) as u64, pulses(period), bpm, |_, _| {});
            // every pulse a beat from a period after the switch: the switch loses at most one
            let from = switch as f64 * HOP_S + period;
            let n = beats.iter().filter(|b| **b > from && **b < 19.5).count() as f64;
            assert!((n - (19.5 - from) / period).abs() <= 1.0, "switch {j}: {n} beats");
        }
    }

    #[test]
    fn random_onsets_tempo_jumps_and_grid_moves_keep_beats_apart() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        for case in 0..200 {
            let hops = (rng.random_range(5.0..40.0) / HOP_S) as u64;
            // onsets: random pulses (some cases dense, some sparse), noise, silent stretches
            let density = rng.random_range(0.0..0.3f64);
            let noise = rng.random_range(0.0..0.2f32);
            let silent_from = rng.random_range(0..hops);
            let silent_len = rng.random_range(0..hops / 2 + 1);
            let oss: Vec<f32> = (0..hops)
                .map(|h| {
                    if (silent_from..silent_from + silent_len).contains(&h) {
                        0.0
                    } else if rng.random_bool(density) {
                        rng.random_range(0.2..2.0)
                    } else {
                        noise * rng.random::<f32>()
                    }
                })
                .collect();
            // tempo: piecewise constant with jumps anywhere in 30-300 BPM, with gaps of no tempo
            let mut tempo = Vec::with_capacity(hops as usize);
            let mut bpm = Some(rng.random_range(30.0..300.0f32));
            for _ in 0..hops {
                if rng.random_bool(0.005) {
                    bpm = if rng.random_bool(0.1) { None } else { Some(rng.random_range(30.0..300.0)) };
                }
                tempo.push(bpm);
            }
            let p = |t: &BeatTracker| t.period_s;
            let mut t = BeatTracker::new(HOP_S, rng.random_range(0.0..0.02), 2.0, BeatConfig::default());
            let moves: Vec<f64> = (0..hops).map(|_| if rng.random_bool(0.02) { [-1.0, -0.5, 0.5, 1.0][rng.random_range(0..4)] } else { 0.0 }).collect();
            let beats = run(&mut t, hops, |h| oss[h as usize], |h| tempo[h as usize], |h, t| {
                let by = moves[h as usize] * p(t);
                if by != 0.0 {
                    t.shift_grid(by);
                }
            });
            assert!(beats.windows(2).all(|w| w[1] > w[0]), "case {case}");
        }
    }
}
