// Distance combinators. Hard ones keep the bound of their inputs (min/max of Lipschitz-1
// functions is Lipschitz 1). The smooth ones use the polynomial smooth minimum: its partial
// derivatives are w and 1-w with w in [0,1], so they also keep Lipschitz 1. With k <= 0 they
// fall back to the hard operator (the source project divided by k there).

fn opUnion(a: f32, b: f32) -> f32 {
    return min(a, b);
}

fn opIntersection(a: f32, b: f32) -> f32 {
    return max(a, b);
}

// a minus b.
fn opDifference(a: f32, b: f32) -> f32 {
    return max(a, -b);
}

// Smooth union with blend radius k; also returns the blend weight of b (x distance, y weight).
fn opSmoothUnionW(a: f32, b: f32, k: f32) -> vec2<f32> {
    if (k <= 0.0) {
        return vec2<f32>(min(a, b), select(0.0, 1.0, b < a));
    }
    let h = clamp(0.5 + 0.5 * (a - b) / k, 0.0, 1.0);
    // Written as a(1-h) + bh (not mix) so a huge a with h = 1 returns b exactly.
    return vec2<f32>(a * (1.0 - h) + b * h - k * h * (1.0 - h), h);
}

fn opSmoothUnion(a: f32, b: f32, k: f32) -> f32 {
    return opSmoothUnionW(a, b, k).x;
}

fn opSmoothIntersection(a: f32, b: f32, k: f32) -> f32 {
    return -opSmoothUnion(-a, -b, k);
}

// Smooth a minus b.
fn opSmoothDifference(a: f32, b: f32, k: f32) -> f32 {
    return -opSmoothUnion(-a, b, k);
}
