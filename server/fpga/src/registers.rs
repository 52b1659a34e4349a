//! The GPU's registers (`rtl/top/regs.v`), filled from a `ParamFrame`: the camera from the
//! rig, palette, channel enables and flight from the mood configuration, scene parameters
//! from the resolved parameters.

use super::float::Fmt;
use super::sdf::FpgaScene;
use raybeat_core::{Error, ParamFrame, Result};
use serde::{Deserialize, Serialize};

/// Largest frame the frame buffer holds.
pub const MAX_W: u32 = 640;
pub const MAX_H: u32 = 480;

/// The sizes the FPGA view offers: 4:3, each with four times the pixels (and about four
/// times the cycles) of the one before. The page picks the largest that keeps its rate.
pub const VIEW_SIZES: [(u32, u32); 3] = [(160, 120), (320, 240), (640, 480)];

/// `"WxH"`, one of [`VIEW_SIZES`]; anything else is BadInput naming the sizes offered.
pub fn parse_view_size(s: &str) -> Result<(u32, u32)> {
    let parsed = s.split_once('x').and_then(|(w, h)| Some((w.trim().parse::<u32>().ok()?, h.trim().parse::<u32>().ok()?)));
    match parsed {
        Some(size) if VIEW_SIZES.contains(&size) => Ok(size),
        _ => Err(not_a_view_size(s)),
    }
}

/// Ok when `width` x `height` is one of [`VIEW_SIZES`].
pub fn check_view_size(width: u32, height: u32) -> Result<()> {
    if VIEW_SIZES.contains(&(width, height)) {
        Ok(())
    } else {
        Err(not_a_view_size(&format!("{width}x{height}")))
    }
}

fn not_a_view_size(s: &str) -> Error {
    let offered = VIEW_SIZES.iter().map(|(w, h)| format!("{w}x{h}")).collect::<Vec<_>>().join(", ");
    Error::bad_input("size", format!("'{s}' is not a view size; one of {offered}"))
}

/// Register values in host units; [`Registers::bits`] turns them into what the RTL reads.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Registers {
    pub width: u32,
    pub height: u32,
    pub eye: [f32; 3],
    /// Look-at matrix rows: dir = M * (x, y, -zplane) / |...|; columns right, up, -forward.
    pub look_at: [[f32; 3]; 3],
    /// Image plane distance in pixels: (height / 2) / tan(fov_y / 2).
    pub zplane: f32,
    pub eps: f32,
    pub max_depth: f32,
    /// Depth-band shifts (powers of two) for R, G, B and fog.
    pub shifts: [i8; 4],
    /// Channel enables R, G, B, fog.
    pub enables: [bool; 4],
    /// Repetition period 2^rep_power (crosses).
    pub rep_power: u8,
    pub iter_cap: u16,
    /// Iteration shading: each step darkens by shade/256 (0 = off).
    pub shade: u8,
    pub params: [f32; 4],
}

/// Register addresses (word addresses of `regs.v`).
pub mod addr {
    pub const CTRL: u8 = 0x00;
    pub const WIDTH: u8 = 0x01;
    pub const HEIGHT: u8 = 0x02;
    pub const EYE: u8 = 0x03;
    pub const LOOK_AT: u8 = 0x06;
    pub const ZPLANE: u8 = 0x0f;
    pub const EPS: u8 = 0x10;
    pub const MAX_DEPTH: u8 = 0x11;
    pub const SHIFTS: u8 = 0x12;
    pub const ENABLES: u8 = 0x13;
    pub const REP: u8 = 0x14;
    pub const ITER_CAP: u8 = 0x15;
    pub const SHADE: u8 = 0x16;
    pub const PARAM: u8 = 0x18;
}

/// The registers as the RTL sees them, in one float format.
#[derive(Debug, Clone, PartialEq)]
pub struct RegBits {
    pub fmt: Fmt,
    pub width: u32,
    pub height: u32,
    pub eye: [u32; 3],
    pub look_at: [[u32; 3]; 3],
    pub zplane: u32,
    pub eps: u32,
    pub max_depth: u32,
    pub shifts: [i8; 4],
    pub enables: [bool; 4],
    pub rep_power: u32,
    pub iter_cap: u32,
    pub shade: u32,
    pub params: [u32; 4],
}

fn normalize(v: [f64; 3]) -> Option<[f64; 3]> {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    (l > 1e-12 && l.is_finite()).then(|| [v[0] / l, v[1] / l, v[2] / l])
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// Look-at rows for a camera at `eye` looking at `target`: columns right, up, -forward.
pub fn look_at(eye: [f32; 3], target: [f32; 3], up: [f32; 3]) -> Result<[[f32; 3]; 3]> {
    let e = eye.map(f64::from);
    let t = target.map(f64::from);
    let f = normalize([t[0] - e[0], t[1] - e[1], t[2] - e[2]]).ok_or_else(|| Error::bad_input("camera", "eye and target coincide"))?;
    let r = normalize(cross(f, up.map(f64::from))).ok_or_else(|| Error::bad_input("camera", "up is parallel to the view direction"))?;
    let u = cross(r, f);
    Ok([0, 1, 2].map(|i| [r[i] as f32, u[i] as f32, -f[i] as f32]))
}

impl Registers {
    /// The source's set-up: 640x480, 53° field of view (z = 480), eye (-3,-4,-5) looking at
    /// the origin, hit below 0.01, miss beyond 80; iteration cap 1000 (the source had none).
    pub fn source_camera(scene: FpgaScene, width: u32, height: u32) -> Registers {
        let (params, rep) = scene.defaults();
        Registers {
            width,
            height,
            eye: [-3.0, -4.0, -5.0],
            look_at: look_at([-3.0, -4.0, -5.0], [0.0; 3], [0.0, 1.0, 0.0]).expect("fixed camera is valid"),
            // 240 / tan(26.565°) = 480 at 640x480: the source's z
            zplane: height as f32,
            eps: 0.01,
            max_depth: 80.0,
            shifts: [4, 5, 3, 2],
            enables: [true; 4],
            rep_power: rep,
            iter_cap: 1000,
            shade: 0,
            params,
        }
    }

    /// The camera of a frame that has no camera for this scene: the source's eye
    /// (-3,-4,-5) (for the shapes scene, whose floor that eye is under, (3,2,-4)), orbiting
    /// the origin about the y axis by 0.2 rad per song second, 53° vertical field of view.
    pub fn orbit_camera(scene: FpgaScene, time: f64) -> raybeat_core::frame::Camera {
        let [x, y, z] = if scene == FpgaScene::Shapes { [3.0, 2.0, -4.0] } else { [-3.0f32, -4.0, -5.0] };
        let (s, c) = (0.2 * time as f32).sin_cos();
        raybeat_core::frame::Camera { eye: [x * c - z * s, y, z * c + x * s], target: [0.0; 3], up: [0.0, 1.0, 0.0], fov_y: 2.0 * (0.5f32).atan() }
    }

    /// Registers for one frame: camera from `frame.camera`, palette and enables from
    /// `frame.visual`, scene parameters from `frame.params` (keys `size`, `radius`,
    /// `floor`, `width`, `period`; missing keys keep the scene's defaults). For the infinite
    /// lattice the eye also flies forward by `flight` speed x 60 units per song second, the
    /// source's fly-through, unless the frame was resolved by the lattice's own rig (which
    /// flies already). A frame resolved for another scene (its `scene` names a WebGPU scene
    /// that is not this one's [`FpgaScene::webgpu_rig_scene`], e.g. synthwave while the FPGA shows the
    /// box) carries a camera aimed elsewhere: [`Registers::orbit_camera`] replaces it. Frame
    /// size 320x240; callers may change it.
    pub fn from_frame(frame: &ParamFrame, scene: &str) -> Registers {
        let s = FpgaScene::parse(scene).unwrap_or(FpgaScene::Box);
        let rig_frame = !frame.scene.is_empty() && s.webgpu_rig_scene() == Some(frame.scene.as_str());
        let foreign = !frame.scene.is_empty() && !rig_frame;
        let (mut params, mut rep) = s.defaults();
        let get = |k: &str| frame.params.get(k).copied().filter(|v| v.is_finite() && *v > 0.0);
        match s {
            FpgaScene::Box => params[0] = get("size").unwrap_or(params[0]),
            FpgaScene::Crosses => {
                params[0] = get("width").unwrap_or(params[0]);
                if let Some(p) = get("period") {
                    rep = p.log2().round().clamp(0.0, 15.0) as u8;
                }
            }
            FpgaScene::BoxMinusSphere | FpgaScene::Shapes => {
                params[0] = get("size").unwrap_or(params[0]);
                params[1] = get("radius").unwrap_or(params[1]);
                params[2] = get("floor").unwrap_or(params[2]);
            }
            FpgaScene::Menger | FpgaScene::Sierpinski => {}
        }
        let cam = if foreign { Registers::orbit_camera(s, frame.time) } else { frame.camera };
        let mut eye = cam.eye;
        let mut target = cam.target;
        if s == FpgaScene::Crosses && !rig_frame {
            let v = frame.visual.flight[0] * 60.0 * frame.time as f32;
            let f = normalize([0, 1, 2].map(|i| f64::from(target[i] - eye[i]))).unwrap_or([0.0, 0.0, -1.0]);
            for i in 0..3 {
                eye[i] += (f[i] as f32) * v;
                target[i] += (f[i] as f32) * v;
            }
        }
        let m = look_at(eye, target, cam.up)
            .or_else(|_| look_at(eye, target, [0.0, 0.0, 1.0]))
            .unwrap_or([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
        let height = 240;
        let fov = if cam.fov_y.is_finite() && cam.fov_y > 0.01 && cam.fov_y < 3.1 { cam.fov_y } else { 1.0 };
        let shifts = frame.visual.color_shift.map(|v| if v.is_finite() { v.round().clamp(-16.0, 16.0) as i8 } else { 0 });
        Registers {
            width: 320,
            height,
            eye: eye.map(|v| if v.is_finite() { v } else { 0.0 }),
            look_at: m,
            zplane: (height as f32 / 2.0) / (fov / 2.0).tan(),
            eps: 0.01,
            max_depth: 80.0,
            shifts,
            enables: frame.visual.channels,
            rep_power: rep,
            iter_cap: 256,
            shade: 0,
            params,
        }
    }

    /// The same view at `width` x `height`: the image plane distance scales with the height,
    /// so the field of view stays (the view's size is a register: the page picks it).
    pub fn with_size(mut self, width: u32, height: u32) -> Registers {
        if self.height > 0 {
            self.zplane *= height as f32 / self.height as f32;
        }
        self.width = width;
        self.height = height;
        self
    }

    /// Check the values a user may have set (frame size, finite floats, ranges).
    pub fn validate(&self) -> Result<()> {
        if self.width == 0 || self.height == 0 || self.width > MAX_W || self.height > MAX_H {
            return Err(Error::bad_input("size", format!("{}x{} is outside 1x1..{MAX_W}x{MAX_H}", self.width, self.height)));
        }
        let floats = self.eye.iter().chain(self.look_at.iter().flatten()).chain(self.params.iter()).chain([&self.zplane, &self.eps, &self.max_depth]);
        if floats.into_iter().any(|v| !v.is_finite()) {
            return Err(Error::bad_input("registers", "a register value is not finite"));
        }
        if self.eps <= 0.0 || self.max_depth <= 0.0 || self.zplane <= 0.0 {
            return Err(Error::bad_input("registers", "eps, max_depth and zplane must be positive"));
        }
        if self.rep_power > 15 || self.iter_cap == 0 {
            return Err(Error::bad_input("registers", "rep_power must be 0..15 and iter_cap at least 1"));
        }
        Ok(())
    }

    /// Register values in format `fmt` (floats truncated, as the host side of the source did).
    pub fn bits(&self, fmt: Fmt) -> RegBits {
        let c = |v: f32| fmt.from_f64(f64::from(v));
        RegBits {
            fmt,
            width: self.width,
            height: self.height,
            eye: self.eye.map(c),
            look_at: self.look_at.map(|r| r.map(c)),
            zplane: c(self.zplane),
            eps: c(self.eps),
            max_depth: c(self.max_depth),
            shifts: self.shifts,
            enables: self.enables,
            rep_power: u32::from(self.rep_power),
            iter_cap: u32::from(self.iter_cap),
            shade: u32::from(self.shade),
            params: self.params.map(c),
        }
    }
}

impl RegBits {
    /// The register writes that load these values (without the start write).
    pub fn writes(&self) -> Vec<(u8, u32)> {
        let mut w = vec![(addr::WIDTH, self.width), (addr::HEIGHT, self.height)];
        for (i, v) in self.eye.iter().enumerate() {
            w.push((addr::EYE + i as u8, *v));
        }
        for (i, v) in self.look_at.iter().flatten().enumerate() {
            w.push((addr::LOOK_AT + i as u8, *v));
        }
        w.push((addr::ZPLANE, self.zplane));
        w.push((addr::EPS, self.eps));
        w.push((addr::MAX_DEPTH, self.max_depth));
        let s = self.shifts.map(|v| u32::from(v as u8));
        w.push((addr::SHIFTS, s[0] | (s[1] << 8) | (s[2] << 16) | (s[3] << 24)));
        let e = self.enables.iter().enumerate().fold(0u32, |acc, (i, &b)| acc | (u32::from(b) << i));
        w.push((addr::ENABLES, e));
        w.push((addr::REP, self.rep_power));
        w.push((addr::ITER_CAP, self.iter_cap));
        w.push((addr::SHADE, self.shade));
        for (i, v) in self.params.iter().enumerate() {
            w.push((addr::PARAM + i as u8, *v));
        }
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn look_at_maps_the_centre_ray_to_the_view_direction() {
        let m = look_at([-3.0, -4.0, -5.0], [0.0; 3], [0.0, 1.0, 0.0]).unwrap();
        // v = (0, 0, -1) -> -column 2 = forward
        let d = [0, 1, 2].map(|i| -m[i][2]);
        let f = [3.0, 4.0, 5.0].map(|c: f32| c / 50f32.sqrt());
        for i in 0..3 {
            assert!((d[i] - f[i]).abs() < 1e-6);
        }
    }

    #[test]
    fn from_frame_takes_palette_and_enables_from_the_mood_configuration() {
        let mut f = ParamFrame::silent(1.0);
        f.visual.color_shift = [7.0, 3.0, 3.0, 2.0];
        f.visual.channels = [true, false, true, true];
        f.params.insert("size".into(), 0.75);
        let r = Registers::from_frame(&f, "box");
        assert_eq!(r.shifts, [7, 3, 3, 2]);
        assert_eq!(r.enables, [true, false, true, true]);
        assert_eq!(r.params[0], 0.75);
        r.validate().unwrap();
        let w = r.bits(super::super::float::FP27).writes();
        assert!(w.contains(&(addr::ENABLES, 0b1101)));
    }

    #[test]
    fn a_frame_resolved_for_a_scene_other_than_this_ones_webgpu_rig_scene_gets_the_orbit_camera() {
        let mut f = ParamFrame::silent(3.0);
        f.scene = "synthwave".into();
        f.camera.eye = [0.0, 2.0, 40.0];
        f.camera.target = [0.0, 2.0, 0.0];
        let r = Registers::from_frame(&f, "box");
        let orbit = Registers::orbit_camera(FpgaScene::Box, 3.0);
        assert_eq!(r.eye, orbit.eye);
        assert_ne!(Registers::orbit_camera(FpgaScene::Box, 4.0).eye, orbit.eye, "the orbit moves with song time");
        // its webgpu_rig_scene's camera is kept: sierpinski frames drive the FPGA sierpinski
        f.scene = "sierpinski".into();
        assert_eq!(Registers::from_frame(&f, "sierpinski").eye, [0.0, 2.0, 40.0]);
        // the page's menger is a repeated sponge flown through: not the FPGA's one sponge
        f.scene = "menger".into();
        assert_eq!(Registers::from_frame(&f, "menger").eye, Registers::orbit_camera(FpgaScene::Menger, 3.0).eye);
        // and a frame that names no scene keeps its camera (the CLI sets one)
        f.scene.clear();
        assert_eq!(Registers::from_frame(&f, "box").eye, [0.0, 2.0, 40.0]);
    }

    #[test]
    fn oversized_frames_are_bad_input() {
        let mut r = Registers::source_camera(FpgaScene::Box, 640, 480);
        r.validate().unwrap();
        r.width = 641;
        assert!(r.validate().unwrap_err().is_bad_input());
    }
}
