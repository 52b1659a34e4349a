//! Whether an image looks designed rather than broken: the luminance range it spans, the
//! balance of its channels and its colourfulness. Issue 19's contact-sheet test holds every
//! scene under every mood configuration to these (a channel-killed monochrome red render
//! spanned 10-18% of the range with two channels at 0%; the goldens span 44-77%).

/// Colour statistics of an sRGB-encoded RGBA8 image (alpha ignored).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Looks {
    /// 1st and 99th percentile of luma (Rec. 709 weights on the encoded values), 0..1.
    pub luma_p01: f32,
    pub luma_p99: f32,
    /// Mean of each channel, 0..255.
    pub channel_means: [f32; 3],
    /// Hasler and Süsstrunk's colourfulness M (2003) on 0..255 values: about 0 for grey,
    /// 15 "slightly colourful", 33 "moderately", 59 "quite", 82 "highly".
    pub colourfulness: f32,
}

impl Looks {
    pub fn of(rgba: &[u8]) -> Looks {
        let n = rgba.len() / 4;
        let mut luma: Vec<f32> = Vec::with_capacity(n);
        let mut sums = [0f64; 3];
        let (mut rg_sum, mut yb_sum, mut rg_sq, mut yb_sq) = (0f64, 0f64, 0f64, 0f64);
        for p in rgba.chunks_exact(4) {
            let (r, g, b) = (p[0] as f32, p[1] as f32, p[2] as f32);
            luma.push((0.2126 * r + 0.7152 * g + 0.0722 * b) / 255.0);
            sums[0] += r as f64;
            sums[1] += g as f64;
            sums[2] += b as f64;
            let rg = (r - g) as f64;
            let yb = (0.5 * (r + g) - b) as f64;
            rg_sum += rg;
            yb_sum += yb;
            rg_sq += rg * rg;
            yb_sq += yb * yb;
        }
        if n == 0 {
            return Looks { luma_p01: 0.0, luma_p99: 0.0, channel_means: [0.0; 3], colourfulness: 0.0 };
        }
        luma.sort_by(f32::total_cmp);
        let pct = |q: f32| luma[((n - 1) as f32 * q).round() as usize];
        let nf = n as f64;
        let var = |sum: f64, sq: f64| (sq / nf - (sum / nf).powi(2)).max(0.0);
        let (s_rg, s_yb) = (var(rg_sum, rg_sq).sqrt(), var(yb_sum, yb_sq).sqrt());
        let (m_rg, m_yb) = (rg_sum / nf, yb_sum / nf);
        let m = (s_rg * s_rg + s_yb * s_yb).sqrt() + 0.3 * (m_rg * m_rg + m_yb * m_yb).sqrt();
        Looks { luma_p01: pct(0.01), luma_p99: pct(0.99), channel_means: sums.map(|s| (s / nf) as f32), colourfulness: m as f32 }
    }

    /// 99th minus 1st percentile of luma: the share of the range the image spans.
    pub fn luma_span(&self) -> f32 {
        self.luma_p99 - self.luma_p01
    }

    /// The weakest channel's mean over the strongest's (0 when one channel is off).
    pub fn channel_balance(&self) -> f32 {
        let [r, g, b] = self.channel_means;
        let (lo, hi) = (r.min(g).min(b), r.max(g).max(b));
        if hi > 0.0 {
            lo / hi
        } else {
            0.0
        }
    }

    /// The targets of issue 19: span >= 40%, balance >= 25%, colourfulness >= 15. Returns
    /// what is missed, empty when all are met.
    pub fn shortfalls(&self) -> Vec<String> {
        let mut out = Vec::new();
        if self.luma_span() < 0.40 {
            out.push(format!("luma spans {:.0}% (< 40%)", 100.0 * self.luma_span()));
        }
        if self.channel_balance() < 0.25 {
            out.push(format!("weakest channel {:.0}% of the strongest (< 25%; means {:.0}/{:.0}/{:.0})", 100.0 * self.channel_balance(), self.channel_means[0], self.channel_means[1], self.channel_means[2]));
        }
        if self.colourfulness < 15.0 {
            out.push(format!("colourfulness {:.1} (< 15)", self.colourfulness));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(f: impl Fn(usize) -> [u8; 3]) -> Vec<u8> {
        (0..1000).flat_map(|i| {
            let [r, g, b] = f(i);
            [r, g, b, 255]
        }).collect()
    }

    #[test]
    fn a_grey_ramp_spans_the_range_but_is_not_colourful() {
        let l = Looks::of(&image(|i| [(i * 255 / 999) as u8; 3]));
        assert!(l.luma_span() > 0.95, "{l:?}");
        assert!(l.colourfulness < 1.0);
        assert!((l.channel_balance() - 1.0).abs() < 1e-6);
        assert_eq!(l.shortfalls().len(), 1, "{:?}", l.shortfalls());
    }

    #[test]
    fn a_red_only_render_fails_balance_and_span() {
        // What a channel kill leaves: a dark red picture with green and blue at 0.
        let l = Looks::of(&image(|i| [(40 + (i % 60)) as u8, 0, 0]));
        assert_eq!(l.channel_balance(), 0.0);
        assert!(l.luma_span() < 0.1);
        assert!(l.shortfalls().len() >= 2);
    }

    #[test]
    fn a_colourful_ramp_meets_every_target() {
        let l = Looks::of(&image(|i| {
            let t = i as f32 / 999.0;
            [(255.0 * t) as u8, (150.0 * t + 50.0 * (t * 6.0).sin().abs()) as u8, (255.0 * (1.0 - t)) as u8]
        }));
        assert!(l.shortfalls().is_empty(), "{:?} {l:?}", l.shortfalls());
        assert!(l.colourfulness > 30.0);
    }
}
