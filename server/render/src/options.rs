//! What a render call may change besides the frame: cone marching, march limits, effects.

/// Options of one render. `None` fields take the scene's catalog `look` value.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderOptions {
    /// Run the cone prepass and start primary rays at its distance.
    pub cone: bool,
    /// Cone tile size K (one cone per K x K pixels).
    pub cone_tile: u32,
    /// Step cap of the cone march.
    pub cone_steps: u32,
    /// The cone stops when the distance falls below stop * cone radius (>= 1).
    pub cone_stop: f32,
    pub max_steps: Option<u32>,
    /// Hit threshold in pixel footprints.
    pub hit_px: Option<f32>,
    pub max_dist: Option<f32>,
    /// Divide steps by the scene's declared Lipschitz bound (off only to show the holes).
    pub relaxation: bool,
    /// Force a step scale (e.g. 0.25 for tiny-step reference renders); overrides relaxation.
    pub step_scale: Option<f32>,
    /// Over-relaxation of primary and reflection rays (Keinert et al. 2014: a step of
    /// omega * g stands only where the free balls of its two ends overlap; 1 = plain steps).
    pub omega: f32,
    /// Over-relaxation of soft-shadow rays (same check; 1 = plain steps).
    pub shadow_omega: f32,
    /// Over-relaxation of the cone prepass (the cone's own free-ball check; 1 = plain steps).
    pub cone_omega: f32,
    pub reflections: Option<u32>,
    /// No reflection ray off a surface whose reflectivity is at most this (0.01 at the least).
    pub reflection_min: f32,
    /// Step cap of reflection rays (default: half the primary cap).
    pub reflection_steps: Option<u32>,
    /// Hit threshold of reflection rays as a multiple of the primary one (>= 1).
    pub reflection_hit_scale: f32,
    pub shadows: bool,
    /// Step cap of a soft-shadow ray.
    pub shadow_steps: u32,
    /// Largest step of a soft-shadow ray in world units (bounds how far its penumbra
    /// samples lie apart).
    pub shadow_max_step: f32,
    pub ao: bool,
    /// AO taps along the normal, spread over the same distances (5 = the original estimate).
    pub ao_taps: u32,
    /// AO also at the surfaces reflection rays hit (their shading is blended in by reflectivity).
    pub reflection_ao: bool,
    /// Adaptive supersampling: pixels whose neighbours differ get this many samples in all
    /// (1 = off).
    pub aa: u32,
    /// Contrast in tone-mapped luminance (l / (1 + l)) to a neighbour that flags a pixel for
    /// supersampling; negative flags every pixel (the converged reference).
    pub aa_contrast: f32,
    /// Relative jump of the primary hit distance to a neighbour (or hit against miss) that
    /// flags a pixel.
    pub aa_depth: f32,
    /// The extra samples of a supersampled pixel trace no bounce off a surface reflecting at
    /// most this (0: the same surfaces as the pixel-centre ray). A sample weighs 1/N of its
    /// pixel and a bounce its reflectivity of that, at about the primary ray's cost.
    pub aa_reflection_min: f32,
    /// At most this many of a pixel's extra samples per dispatch of the aa pass; more run as
    /// further dispatches, summed exactly (the same image for any chunk). Why: lavapipe
    /// (llvmpipe) ends every loop of a shader invocation once 65535 loop iterations have run
    /// in it, all loops together, per group of 8 lanes (gallivm's LP_MAX_TGSI_LOOP_ITERATIONS).
    /// A 16-sample menger pixel of the converged reference ran past that: it came out cut
    /// short, and differently with different pixels beside it in its lane group.
    pub aa_chunk: u32,
    pub bloom: bool,
    /// Also read back the HDR buffer (rgba16float as f32; alpha = primary hit distance, -1 miss).
    pub read_hdr: bool,
    /// Also read back the cone prepass's start distance per tile (row-major; empty when off).
    pub read_cone: bool,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            cone: true,
            cone_tile: 8,
            cone_steps: 64,
            cone_stop: 1.0,
            max_steps: None,
            hit_px: None,
            max_dist: None,
            relaxation: true,
            step_scale: None,
            omega: 1.6,
            shadow_omega: 1.0,
            cone_omega: 1.0,
            reflections: None,
            reflection_min: 0.01,
            reflection_steps: None,
            reflection_hit_scale: 1.0,
            shadows: true,
            shadow_steps: 48,
            shadow_max_step: 0.5,
            ao: true,
            ao_taps: 5,
            reflection_ao: true,
            aa: 1,
            aa_contrast: 0.1,
            aa_depth: 0.1,
            aa_reflection_min: 0.0,
            aa_chunk: 3,
            bloom: true,
            read_hdr: false,
            read_cone: false,
        }
    }
}

/// The named quality levels `RenderOptions::level` knows, with what each is for
/// (measured: docs/render.md, "Quality switches and levels").
pub const LEVELS: &[(&str, &str)] = &[
    ("default", "the defaults: over-relaxed primary and reflection rays, 48 plain shadow steps of <= 0.5, 5 AO taps, hit 0.75 px (the scene's), no AA"),
    ("fast", "issue 20's cheaper frame: every marched ray over-relaxed, 24 shadow steps of <= 1.5, 3 AO taps and none at reflection hits, reflections only off surfaces reflecting > 0.1 with 20 steps, and a tighter hit threshold (0.25 px) that the savings pay for"),
    ("aa", "anti-aliased at about the defaults' cost: 2 samples where neighbours differ, a 0.15 px hit threshold, and fast's cheap savings (relaxed shadow and cone rays, 32 shadow steps of <= 1.5, 3 AO taps, none at reflection hits); the extra samples trace no bounce off surfaces reflecting <= 0.1"),
    ("fast-aa", "fast with a 0.15 px hit threshold and 4 samples where neighbours differ"),
];

impl RenderOptions {
    /// The named quality level (see [`LEVELS`]), or None for an unknown name.
    pub fn level(name: &str) -> Option<RenderOptions> {
        let d = RenderOptions::default();
        let fast = RenderOptions {
            shadow_omega: 1.6,
            cone_omega: 1.6,
            shadow_steps: 24,
            shadow_max_step: 1.5,
            ao_taps: 3,
            reflection_ao: false,
            reflection_min: 0.1,
            reflection_steps: Some(20),
            hit_px: Some(0.25),
            ..d.clone()
        };
        match name {
            "default" => Some(d),
            "fast" => Some(fast),
            "aa" => Some(RenderOptions {
                aa: 2,
                hit_px: Some(0.15),
                shadow_omega: 1.6,
                cone_omega: 1.6,
                shadow_steps: 32,
                shadow_max_step: 1.5,
                ao_taps: 3,
                reflection_ao: false,
                aa_reflection_min: 0.1,
                ..d
            }),
            "fast-aa" => Some(RenderOptions { aa: 4, hit_px: Some(0.15), ..fast }),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_listed_level_exists_and_default_is_the_default() {
        for (name, _) in LEVELS {
            assert!(RenderOptions::level(name).is_some(), "{name}");
        }
        assert_eq!(RenderOptions::level("default"), Some(RenderOptions::default()));
        assert_eq!(RenderOptions::level("nope"), None);
    }
}
