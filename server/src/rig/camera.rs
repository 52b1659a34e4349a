//! Camera from the scene's defaults, its motion, the frame's clock and the mood's flight.
//! Everything is a function of song time and the hit integrals (no summed deltas), so a
//! frame rendered alone at time t matches the same frame in a stream.

use crate::frame::{Camera, ParamFrame};
use crate::scene::{CameraDef, CameraMotion};
use glam::{Quat, Vec3};

/// Default mood flight speed; the shake scales by flight.speed / this.
const DEFAULT_FLIGHT_SPEED: f32 = 0.05;

pub fn resolve_camera(def: &CameraDef, f: &ParamFrame) -> Camera {
    let t = f.time as f32;
    let integral = if f.hit_integrals.all.is_finite() { f.hit_integrals.all } else { 0.0 };
    let eye0 = Vec3::from(def.eye);
    let target0 = Vec3::from(def.target);
    let up = Vec3::from(def.up).try_normalize().unwrap_or(Vec3::Y);
    let [speed, turn, _rate] = f.visual.flight.map(|v| if v.is_finite() { v } else { 0.0 });
    // The mood's "turn" sways the view side to side (radians of yaw amplitude).
    let sway = (t * 0.37).sin() * (turn * 4.0).clamp(0.0, 0.5);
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
