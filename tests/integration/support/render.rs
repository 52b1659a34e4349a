//! Shared by the GPU render tests: one renderer per test binary on the software adapter,
//! resolved synthetic frames, and golden-image comparison.


use raybeat_lab::render::compare;
use raybeat_lab::render::synthetic::synthetic_frame;
use raybeat_render::{gpu, png, Renderer};
use raybeat_core::rig::Rig;
use raybeat_core::scene::catalog;
use raybeat_core::{Error, ParamFrame};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard, OnceLock};

pub const W: u32 = 160;
pub const H: u32 = 90;

/// The shared renderer, or None when there is no adapter (the tests then say so and pass,
/// unless RAYBEAT_REQUIRE_GPU=1, as CI sets, where a missing adapter fails them).
pub fn renderer() -> Option<MutexGuard<'static, Renderer>> {
    static R: OnceLock<Option<Mutex<Renderer>>> = OnceLock::new();
    let r = R.get_or_init(|| match gpu::headless_device() {
        Ok((d, q)) => Some(Mutex::new(Renderer::new(d, q))),
        Err(Error::Unavailable(msg)) if std::env::var("RAYBEAT_REQUIRE_GPU").as_deref() != Ok("1") => {
            eprintln!("SKIPPED: no adapter: {msg}");
            None
        }
        Err(e) => panic!("adapter setup failed: {e}"),
    });
    r.as_ref().map(|m| m.lock().unwrap_or_else(|p| p.into_inner()))
}

/// The synthetic frame at t, resolved by the scene's default rig.
pub fn frame(scene: &str, t: f64) -> ParamFrame {
    let mut f = synthetic_frame(t);
    Rig::for_scene(catalog().get(scene).unwrap()).resolve(&mut f, &BTreeMap::new());
    f
}

pub fn golden_dir() -> PathBuf {
    super::repo("tests/golden")
}

/// Golden metric: mean absolute difference over RGB <= MAX_MEAN (1/255 units) and at most
/// MAX_FRAC_OVER of the pixels differing by more than OVER in any channel. Loose enough for
/// another LLVM version's rounding, tight enough that any visible change fails.
pub const MAX_MEAN: f64 = 1.0;
pub const OVER: u8 = 16;
pub const MAX_FRAC_OVER: f64 = 0.01;

/// Compare against tests/golden/<name>.png. A missing reference fails unless BLESS=1
/// (which writes it); on a mismatch <name>-actual.png and <name>-difference.png are written.
pub fn check_golden(name: &str, w: u32, h: u32, rgba: &[u8]) {
    let path = golden_dir().join(format!("{name}.png"));
    let bless = std::env::var("BLESS").as_deref() == Ok("1");
    if bless {
        png::write_png(&path, w, h, rgba).unwrap();
        eprintln!("blessed {}", path.display());
        return;
    }
    let (rw, rh, reference) = match png::read_png(&path) {
        Ok(r) => r,
        Err(e) => panic!("missing golden image {} ({e}); run with BLESS=1 to create it", path.display()),
    };
    assert_eq!((rw, rh), (w, h), "{name}: golden size");
    let d = compare::diff(&reference, rgba, OVER);
    if d.mean_abs > MAX_MEAN || d.frac_over > MAX_FRAC_OVER {
        let dir = golden_dir();
        png::write_png(&dir.join(format!("{name}-actual.png")), w, h, rgba).unwrap();
        png::write_png(&dir.join(format!("{name}-difference.png")), w, h, &compare::difference_image(&reference, rgba)).unwrap();
        panic!(
            "{name}: mean abs {:.3} (max {MAX_MEAN}), {:.3}% of pixels over {OVER}/255 (max {}%), worst {}; wrote {name}-actual.png and {name}-difference.png",
            d.mean_abs,
            100.0 * d.frac_over,
            100.0 * MAX_FRAC_OVER,
            d.max
        );
    }
}
