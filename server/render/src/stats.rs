//! SDF evaluation counts per pass, read back from the stats buffer's atomics.

use serde::Serialize;

#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct EvalStats {
    pub pixels: u64,
    /// SDF evaluations of the cone prepass.
    pub cone: u64,
    /// SDF evaluations of primary rays (main pass marching).
    pub primary: u64,
    pub normal: u64,
    pub shadow: u64,
    pub ao: u64,
    /// Everything evaluated for reflection bounces (marching, normals, AO).
    pub reflection: u64,
    /// Primary rays that ran out of steps.
    pub exhausted: u64,
    /// Primary rays that hit a surface.
    pub hits: u64,
}

impl EvalStats {
    pub fn from_counters(c: &[u32; 8], pixels: u64) -> Self {
        EvalStats {
            pixels,
            cone: c[0] as u64,
            primary: c[1] as u64,
            normal: c[2] as u64,
            shadow: c[3] as u64,
            ao: c[4] as u64,
            reflection: c[5] as u64,
            exhausted: c[6] as u64,
            hits: c[7] as u64,
        }
    }

    fn per_pixel(&self, v: u64) -> f64 {
        v as f64 / self.pixels.max(1) as f64
    }

    /// Primary-ray evaluations per pixel, the cone prepass included (what cone marching
    /// must reduce to pay for itself).
    pub fn primary_with_cone_per_pixel(&self) -> f64 {
        self.per_pixel(self.primary + self.cone)
    }

    pub fn primary_per_pixel(&self) -> f64 {
        self.per_pixel(self.primary)
    }

    pub fn cone_per_pixel(&self) -> f64 {
        self.per_pixel(self.cone)
    }

    pub fn total(&self) -> u64 {
        self.cone + self.primary + self.normal + self.shadow + self.ao + self.reflection
    }

    pub fn total_per_pixel(&self) -> f64 {
        self.per_pixel(self.total())
    }
}
