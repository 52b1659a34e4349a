// The one entry into the scene's distance field, with per-category evaluation counting
// (count_eval: passes/stats.wgsl, or the no-op passes/stats_off.wgsl where nobody reads counts),
// and the camera model shared by the cone prepass and the main pass (so both march the same
// rays through the same scene).

// Evaluation counter categories (indices into the stats buffer).
const STAT_CONE: u32 = 0u;
const STAT_PRIMARY: u32 = 1u;
const STAT_NORMAL: u32 = 2u;
const STAT_SHADOW: u32 = 3u;
const STAT_AO: u32 = 4u;
const STAT_REFLECTION: u32 = 5u;
const STAT_EXHAUSTED: u32 = 6u;   // primary rays that ran out of steps
const STAT_HITS: u32 = 7u;        // primary rays that hit a surface
const STAT_COUNT: u32 = 8u;

var<private> g_category: u32 = 1u;

// False while the anti-aliasing pass traces a pixel's extra samples: their evaluations count
// in their categories, but rays out of steps and hits stay one per pixel.
var<private> g_count_rays: bool = true;

fn map(p: vec3<f32>) -> f32 {
    count_eval(g_category);
    return scene_sdf(p);
}

struct Ray {
    origin: vec3<f32>,
    dir: vec3<f32>,
}

// Look-at basis from the Globals camera (right, up, forward).
fn camera_basis() -> mat3x3<f32> {
    let eye = globals.cam_eye.xyz;
    let fwd = safe_normalize(globals.cam_target.xyz - eye, vec3<f32>(0.0, 0.0, -1.0));
    var right = cross(fwd, globals.cam_up.xyz);
    if (dot(right, right) < 1e-12) {
        right = cross(fwd, vec3<f32>(1.0, 0.0, 0.0));
    }
    right = safe_normalize(right, vec3<f32>(1.0, 0.0, 0.0));
    let up = cross(right, fwd);
    return mat3x3<f32>(right, up, fwd);
}

// Ray through a point of the image given in pixel coordinates (pixel centres at +0.5,
// y down). The image plane is at distance 1 with a vertical extent of 2 tan(fov_y/2).
fn camera_ray(pixel: vec2<f32>) -> Ray {
    let basis = camera_basis();
    let pix_tan = globals.cam_up.w;
    let uv = vec2<f32>(pixel.x - 0.5 * globals.resolution.x, 0.5 * globals.resolution.y - pixel.y) * pix_tan;
    var r: Ray;
    r.origin = globals.cam_eye.xyz;
    r.dir = normalize(basis[0] * uv.x + basis[1] * uv.y + basis[2]);
    return r;
}

// World-space width of one pixel at distance t along a ray.
fn footprint(t: f32) -> f32 {
    return max(t, 1e-3) * globals.cam_up.w;
}
