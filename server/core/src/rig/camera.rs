//! Camera from the scene's defaults, its motion, the frame's clock and the mood's flight.
//! Everything is a function of song time and the hit integrals (no summed deltas), so a
//! frame rendered alone at time t matches the same frame in a stream.

use crate::frame::{Camera, ParamFrame};
use crate::scene::{CameraDef, CameraMotion};
use glam::{Quat, Vec3};

/// Default mood flight speed; the shake scales by flight.speed / this.
const DEFAULT_FLIGHT_SPEED: f32 = 0.05;

/// Sway rates (rad/s) of the slow and the quick side-to-side wander.
const SLOW_SWAY: f32 = 0.37;
const QUICK_SWAY: f32 = 1.9;
/// The configurations' flight rates span 0.001 (calm) .. 0.015 (angry-high).
const RATE_CALM: f32 = 0.001;
const RATE_QUICK: f32 = 0.015;

/// Yaw of the view (radians) from the mood's flight: `turn` sets how far it sways (4 x turn,
/// at most 0.5 rad), `rate` how quickly, by mixing a slow and a quick wave. A mix rather than
/// rate x time as the phase: during a 2-beat blend between configurations the phase would
/// sweep by (rate change) x (song time), spinning the view late in a song; the mix moves it
/// by at most the amplitude.
pub fn sway_angle(t: f32, turn: f32, rate: f32) -> f32 {
    let quick = ((rate - RATE_CALM) / (RATE_QUICK - RATE_CALM)).clamp(0.0, 1.0);
    let wave = (1.0 - quick) * (t * SLOW_SWAY).sin() + quick * (t * QUICK_SWAY).sin();
    wave * (turn * 4.0).clamp(0.0, 0.5)
}

pub fn resolve_camera(def: &CameraDef, f: &ParamFrame) -> Camera {
    let t = f.time as f32;
    let integral = if f.hit_integrals.all.is_finite() { f.hit_integrals.all } else { 0.0 };
    let eye0 = Vec3::from(def.eye);
    let target0 = Vec3::from(def.target);
    let up = Vec3::from(def.up).try_normalize().unwrap_or(Vec3::Y);
    let [speed, turn, rate] = f.visual.flight.map(|v| if v.is_finite() { v } else { 0.0 });
    let sway = sway_angle(t, turn, rate);
    let (mut eye, mut target) = match def.motion {
        CameraMotion::Fixed => (eye0, target0),
        CameraMotion::Orbit => {
            let angle = def.rate * t + def.integral_gain * integral + sway;
            let q = Quat::from_axis_angle(up, angle);
            (target0 + q * (eye0 - target0), target0)
        }
        CameraMotion::Fly => {
            let dir = Vec3::from(def.fly_dir.unwrap_or([0.0, 0.0, 1.0])).try_normalize().unwrap_or(Vec3::Z);
            let dist = def.rate * t + def.integral_gain * integral;
            let eye = eye0 + dir * dist;
            let look = Quat::from_axis_angle(up, sway) * (target0 - eye0);
            (eye, eye + look)
        }
    };
    // Shake: a smooth pseudo-random offset of the eye and target, scaled by the bass hit.
    let hit = if f.hits.bass.is_finite() { f.hits.bass.clamp(0.0, 1.0) } else { 0.0 };
    let amount = def.shake * hit * (speed / DEFAULT_FLIGHT_SPEED).clamp(0.0, 4.0);
    if amount > 0.0 {
        let n = Vec3::new((t * 31.0).sin() + (t * 17.3).sin(), (t * 27.1).sin() + (t * 13.7).cos(), (t * 23.9).cos()) * 0.5;
        eye += n * amount;
        target += n * amount;
    }
    let ok = eye.is_finite() && target.is_finite();
    Camera {
        eye: if ok { eye.to_array() } else { def.eye },
        target: if ok { target.to_array() } else { def.target },
        up: up.to_array(),
        fov_y: def.fov_y_deg.to_radians(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::catalog;

    #[test]
    fn fly_camera_advances_with_time_and_with_the_hit_integral() {
        let def = &catalog().get("lattice").unwrap().camera;
        let mut f = ParamFrame::silent(0.0);
        let c0 = resolve_camera(def, &f);
        f.time = 2.0;
        let c1 = resolve_camera(def, &f);
        f.hit_integrals.all = 4.0;
        let c2 = resolve_camera(def, &f);
        assert!(c1.eye[2] > c0.eye[2] && c2.eye[2] > c1.eye[2]);
        assert!((c1.fov_y - 70f32.to_radians()).abs() < 1e-6, "fov in radians");
    }

    fn with_flight(t: f64, flight: [f32; 3]) -> ParamFrame {
        let mut f = ParamFrame::silent(t);
        f.visual.flight = flight;
        f
    }

    #[test]
    fn the_flight_rate_changes_the_orbit_path_and_turn_scales_it() {
        // Regression: the configurations' flight "rate" was carried in every frame but never
        // read by the rig (only speed and turn were).
        let def = &catalog().get("metaballs").unwrap().camera;
        let path = |flight: [f32; 3]| -> Vec<[f32; 3]> { (0..40).map(|i| resolve_camera(def, &with_flight(i as f64 * 0.25, flight)).eye).collect() };
        let dist = |a: &[[f32; 3]], b: &[[f32; 3]]| a.iter().zip(b).map(|(p, q)| (Vec3::from(*p) - Vec3::from(*q)).length()).fold(0.0f32, f32::max);
        let (calm, quick) = (path([0.2, 0.05, 0.001]), path([0.2, 0.05, 0.015]));
        assert!(dist(&calm, &quick) > 0.1, "rate must move the eye: {}", dist(&calm, &quick));
        // The quick sway turns the view faster: larger eye steps between frames.
        let step = |p: &[[f32; 3]]| p.windows(2).map(|w| (Vec3::from(w[1]) - Vec3::from(w[0])).length()).sum::<f32>();
        assert!(step(&quick) > step(&calm), "quick {} calm {}", step(&quick), step(&calm));
        // With no turn there is no sway, so the rate has nothing to act on.
        assert!(dist(&path([0.2, 0.0, 0.001]), &path([0.2, 0.0, 0.015])) < 1e-6);
        // Turn alone changes the path too.
        assert!(dist(&path([0.2, 0.0, 0.001]), &calm) > 0.1);
    }

    #[test]
    fn a_small_rate_change_late_in_a_song_moves_the_view_a_little() {
        // Blends interpolate the rate; the sway must follow smoothly at any song time.
        for t in [1.0, 600.0, 3600.0] {
            let a = sway_angle(t, 0.05, 0.008);
            let b = sway_angle(t, 0.05, 0.0081);
            assert!((a - b).abs() < 0.01, "t={t}: {a} vs {b}");
            assert!(a.abs() <= 0.2 + 1e-6);
        }
    }

    #[test]
    fn orbit_keeps_its_distance_to_the_target() {
        let def = &catalog().get("metaballs").unwrap().camera;
        let d0 = (Vec3::from(def.eye) - Vec3::from(def.target)).length();
        for t in [0.0, 1.0, 13.7, 600.0] {
            let c = resolve_camera(def, &ParamFrame::silent(t));
            let d = (Vec3::from(c.eye) - Vec3::from(c.target)).length();
            assert!((d - d0).abs() < 1e-3, "t={t}: {d} vs {d0}");
        }
    }
}
