//! The rig: how frame signals drive scene parameters and the camera.
//!
//! A [`Rig`] holds one [`Mapping`] per scene parameter (the catalog's default driver until
//! the user sets another) and the smoothing state of one stream. [`Rig::resolve`] fills a
//! frame's `scene`, `params` (every catalog parameter, clamped to its range) and `camera`.
//! Smoothing runs on the frame's song time, never on wall-clock deltas; a seek (time going
//! back or jumping more than a second) restarts it at the target.

mod camera;

pub use camera::resolve_camera;
use crate::signal::Source;

use crate::error::{Error, Result};
use crate::frame::ParamFrame;
use crate::scene::SceneDef;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// One parameter's driver: value = offset + gain * signal(source), smoothed with time
/// constant `smoothing_s` seconds, clamped to [min, max] and to the parameter's range.
#[cfg_attr(test, derive(ts_rs::TS))]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Mapping {
    pub param: String,
    /// "hits.bass", "levels.mid", "beat.phase", "beat.pulse", "beat.bar_phase",
    /// `"lfo:<name>"`, `"hit_integrals.all"`, `"band:<n>"`, "time", "const", ... (see [`Source`]).
    pub source: String,
    pub gain: f32,
    pub offset: f32,
    pub min: f32,
    pub max: f32,
    pub smoothing_s: f32,
}

/// A seek: time went backwards or jumped further than this (seconds) since the last frame.
const SEEK_GAP_S: f64 = 1.0;

#[derive(Debug, Clone)]
struct Slot {
    mapping: Mapping,
    source: Source,
    /// Smoothed value and the song time it was computed for.
    state: Option<(f32, f64)>,
}

/// Parameter mappings and smoothing state for one stream of one scene.
#[derive(Debug, Clone)]
pub struct Rig {
    scene: SceneDef,
    slots: Vec<Slot>,
}

impl Rig {
    /// A rig with the catalog's default drivers for every parameter.
    pub fn for_scene(def: &SceneDef) -> Rig {
        let slots = def
            .params
            .iter()
            .map(|p| Slot {
                mapping: Mapping {
                    param: p.name.clone(),
                    source: p.driver.source.clone(),
                    gain: p.driver.gain,
                    offset: p.driver.offset,
                    min: p.min,
                    max: p.max,
                    smoothing_s: p.driver.smoothing_s,
                },
                // The catalog test checks every default source parses.
                source: Source::parse(&p.driver.source).unwrap_or(Source::Const),
                state: None,
            })
            .collect();
        Rig { scene: def.clone(), slots }
    }

    pub fn scene(&self) -> &SceneDef {
        &self.scene
    }

    /// The current mapping of every parameter, in catalog order.
    pub fn mappings(&self) -> impl Iterator<Item = &Mapping> {
        self.slots.iter().map(|s| &s.mapping)
    }

    /// Replace one parameter's mapping. Errors name the field and the reason (the REST API
    /// returns them as 422); on error the rig is unchanged.
    pub fn set_mapping(&mut self, m: Mapping) -> Result<()> {
        let idx = self
            .scene
            .param_index(&m.param)
            .ok_or_else(|| Error::bad_input("param", format!("scene {} has no parameter {:?}", self.scene.name, m.param)))?;
        let source = Source::parse(&m.source).map_err(|e| Error::bad_input("source", e))?;
        for (field, v) in [("gain", m.gain), ("offset", m.offset), ("min", m.min), ("max", m.max), ("smoothing_s", m.smoothing_s)] {
            if !v.is_finite() {
                return Err(Error::bad_input(field, "must be a finite number"));
            }
        }
        if m.min > m.max {
            return Err(Error::bad_input("min", format!("min {} is above max {}", m.min, m.max)));
        }
        if m.smoothing_s < 0.0 {
            return Err(Error::bad_input("smoothing_s", "must be >= 0 seconds"));
        }
        let def = &self.scene.params[idx];
        if m.max < def.min || m.min > def.max {
            return Err(Error::bad_input(
                "min",
                format!("[{}, {}] does not overlap the range [{}, {}] of {}", m.min, m.max, def.min, def.max, def.name),
            ));
        }
        self.slots[idx] = Slot { mapping: m, source, state: None };
        Ok(())
    }

    /// Check a user override before storing it: the parameter exists and the value is finite.
    /// (Values outside the range are accepted and clamped by `resolve`.)
    pub fn validate_override(&self, name: &str, value: f32) -> Result<()> {
        if self.scene.param_index(name).is_none() {
            return Err(Error::bad_input(name, format!("scene {} has no such parameter", self.scene.name)));
        }
        if !value.is_finite() {
            return Err(Error::bad_input(name, "override must be a finite number"));
        }
        Ok(())
    }

    /// Forget the smoothing state (e.g. on a new song).
    pub fn reset(&mut self) {
        for s in &mut self.slots {
            s.state = None;
        }
    }

    /// Fill `frame.scene`, `frame.params` (every catalog parameter, clamped to its range;
    /// overrides win over mappings and are not smoothed; unknown overrides are ignored)
    /// and `frame.camera`.
    pub fn resolve(&mut self, frame: &mut ParamFrame, overrides: &BTreeMap<String, f32>) {
        frame.scene = self.scene.name.clone();
        let now = frame.time;
        let mut params = BTreeMap::new();
        for (slot, def) in self.slots.iter_mut().zip(&self.scene.params) {
            let value = match overrides.get(&def.name).filter(|v| v.is_finite()) {
                Some(&v) => {
                    slot.state = None;
                    v
                }
                None => {
                    let m = &slot.mapping;
                    let raw = m.offset + m.gain * slot.source.value(frame);
                    let target = if raw.is_finite() { raw.clamp(m.min, m.max) } else { def.default };
                    let smoothed = match slot.state {
                        Some((prev, t_prev)) if m.smoothing_s > 0.0 && now >= t_prev && now - t_prev <= SEEK_GAP_S => {
                            let alpha = 1.0 - (-((now - t_prev) as f32) / m.smoothing_s).exp();
                            prev + (target - prev) * alpha
                        }
                        _ => target,
                    };
                    slot.state = Some((smoothed, now));
                    smoothed
                }
            };
            params.insert(def.name.clone(), value.clamp(def.min, def.max));
        }
        frame.params = params;
        frame.camera = resolve_camera(&self.scene.camera, frame);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::catalog;

    fn menger_rig() -> Rig {
        Rig::for_scene(catalog().get("menger").unwrap())
    }

    #[test]
    fn silent_frame_resolves_every_param_to_its_silent_value_inside_range() {
        for def in &catalog().scenes {
            let mut rig = Rig::for_scene(def);
            let mut f = ParamFrame::silent(2.0);
            rig.resolve(&mut f, &BTreeMap::new());
            assert_eq!(f.scene, def.name);
            assert_eq!(f.params.len(), def.params.len());
            for p in &def.params {
                let v = f.params[&p.name];
                assert!(v >= p.min && v <= p.max, "{}.{} = {v}", def.name, p.name);
            }
            assert!(f.all_finite());
        }
    }

    #[test]
    fn hits_drive_the_default_mapping_and_overrides_win() {
        let mut rig = menger_rig();
        let mut f = ParamFrame::silent(1.0);
        f.hits.all = 1.0;
        rig.resolve(&mut f, &BTreeMap::new());
        // glow = 0.2 + 2.0 * hits.all, unsmoothed on the first frame.
        assert!((f.params["glow"] - 2.2).abs() < 1e-5);
        let mut ov = BTreeMap::new();
        ov.insert("glow".to_string(), 99.0);
        rig.resolve(&mut f, &ov);
        assert_eq!(f.params["glow"], 3.0, "override clamped to the range");
    }

    #[test]
    fn smoothing_follows_song_time_and_restarts_on_seek() {
        let mut rig = menger_rig();
        rig.set_mapping(Mapping { param: "glow".into(), source: "hits.all".into(), gain: 1.0, offset: 0.0, min: 0.0, max: 3.0, smoothing_s: 0.5 })
            .unwrap();
        let mut f = ParamFrame::silent(0.0);
        rig.resolve(&mut f, &BTreeMap::new());
        assert_eq!(f.params["glow"], 0.0);
        f.time = 0.5;
        f.hits.all = 1.0;
        rig.resolve(&mut f, &BTreeMap::new());
        let expected = 1.0 - (-1.0f32).exp();
        assert!((f.params["glow"] - expected).abs() < 1e-5, "{}", f.params["glow"]);
        // Seek back: jump straight to the target.
        f.time = 0.1;
        rig.resolve(&mut f, &BTreeMap::new());
        assert!((f.params["glow"] - 1.0).abs() < 1e-6);
    }

    #[test]
    fn bad_mappings_are_rejected_naming_the_field() {
        let mut rig = menger_rig();
        let good = Mapping { param: "glow".into(), source: "levels.mid".into(), gain: 1.0, offset: 0.0, min: 0.0, max: 1.0, smoothing_s: 0.1 };
        let cases = [
            (Mapping { param: "nope".into(), ..good.clone() }, "param"),
            (Mapping { source: "levels.treble".into(), ..good.clone() }, "source"),
            (Mapping { source: "band:64".into(), ..good.clone() }, "source"),
            (Mapping { gain: f32::NAN, ..good.clone() }, "gain"),
            (Mapping { min: 2.0, max: 1.0, ..good.clone() }, "min"),
            (Mapping { smoothing_s: -1.0, ..good.clone() }, "smoothing_s"),
            (Mapping { min: 10.0, max: 20.0, ..good.clone() }, "min"),
        ];
        for (m, field) in cases {
            match rig.set_mapping(m.clone()) {
                Err(Error::BadInput { what, .. }) => assert_eq!(what, field, "{m:?}"),
                other => panic!("{m:?} gave {other:?}"),
            }
        }
        rig.set_mapping(good).unwrap();
    }

    #[test]
    fn non_finite_signals_fall_back_to_the_default_never_nan() {
        let mut rig = menger_rig();
        let mut f = ParamFrame::silent(0.0);
        f.hits.all = f32::NAN;
        f.hit_integrals.all = f32::INFINITY;
        rig.resolve(&mut f, &BTreeMap::new());
        assert!(f.params.values().all(|v| v.is_finite()));
        assert!(f.camera.eye.iter().all(|v| v.is_finite()));
    }
}
