//! A small SVG line chart for the bench commands: one polyline per series, each point
//! labelled (e.g. by the setting that produced it). No plotting dependency: the charts are
//! a few dozen elements, and the SVG opens in any browser.

use raybeat_core::Error;
use std::fmt::Write;
use std::path::Path;

pub struct Series {
    pub name: String,
    /// (x, y, label)
    pub points: Vec<(f64, f64, String)>,
}

pub struct Chart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
}

const COLOURS: [&str; 6] = ["#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"];

impl Chart {
    pub fn svg(&self) -> String {
        let (cw, ch, m) = (640.0, 400.0, 60.0);
        let all = || self.series.iter().flat_map(|s| s.points.iter());
        let (xmin, xmax) = span(all().map(|p| p.0));
        let (ymin, ymax) = span(all().map(|p| p.1));
        let x = |v: f64| m + (v - xmin) / (xmax - xmin) * (cw - 2.0 * m);
        let y = |v: f64| ch - m - (v - ymin) / (ymax - ymin) * (ch - 2.0 * m);
        let mut s = String::new();
        // Writing to a String cannot fail.
        let _ = writeln!(s, r#"<svg xmlns="http://www.w3.org/2000/svg" width="{cw}" height="{ch}" font-family="sans-serif" font-size="11">"#);
        let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
        let _ = writeln!(s, r#"<text x="{}" y="20" text-anchor="middle" font-size="13">{}</text>"#, cw / 2.0, esc(&self.title));
        let _ = writeln!(s, r#"<line x1="{m}" y1="{}" x2="{}" y2="{}" stroke="black"/>"#, ch - m, cw - m, ch - m);
        let _ = writeln!(s, r#"<line x1="{m}" y1="{m}" x2="{m}" y2="{}" stroke="black"/>"#, ch - m);
        let _ = writeln!(s, r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#, cw / 2.0, ch - 20.0, esc(&self.x_label));
        let _ = writeln!(s, r#"<text x="15" y="{}" transform="rotate(-90 15 {})" text-anchor="middle">{}</text>"#, ch / 2.0, ch / 2.0, esc(&self.y_label));
        for i in 0..=4 {
            let xv = xmin + (xmax - xmin) * i as f64 / 4.0;
            let yv = ymin + (ymax - ymin) * i as f64 / 4.0;
            let _ = writeln!(s, r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#, x(xv), ch - m + 15.0, tick(xv));
            let _ = writeln!(s, r#"<text x="{:.1}" y="{:.1}" text-anchor="end">{}</text>"#, m - 5.0, y(yv) + 4.0, tick(yv));
        }
        for (k, ser) in self.series.iter().enumerate() {
            let c = COLOURS[k % COLOURS.len()];
            let line: Vec<String> = ser.points.iter().map(|p| format!("{:.1},{:.1}", x(p.0), y(p.1))).collect();
            let _ = writeln!(s, r#"<polyline fill="none" stroke="{c}" stroke-width="2" points="{}"/>"#, line.join(" "));
            for p in &ser.points {
                let _ = writeln!(
                    s,
                    r#"<circle cx="{:.1}" cy="{:.1}" r="3" fill="{c}"/><text x="{:.1}" y="{:.1}" fill="{c}">{}</text>"#,
                    x(p.0),
                    y(p.1),
                    x(p.0) + 4.0,
                    y(p.1) - 4.0,
                    esc(&p.2)
                );
            }
            let _ = writeln!(s, r#"<text x="{}" y="{}" fill="{c}">{}</text>"#, cw - m - 110.0, m + 15.0 * k as f64, esc(&ser.name));
        }
        s.push_str("</svg>\n");
        s
    }

    pub fn write(&self, path: &Path) -> raybeat_core::Result<()> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| Error::user_file(dir, e))?;
        }
        std::fs::write(path, self.svg()).map_err(|e| Error::user_file(path, e))
    }
}

/// The axis range: 0 up to 5% above the largest value when all are positive, else the data
/// range padded by 5%; never empty.
fn span(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let lo = if lo >= 0.0 { 0.0 } else { lo - 0.05 * (hi - lo) };
    let hi = if hi > lo { hi + 0.05 * (hi - lo) } else { lo + 1.0 };
    (lo, hi)
}

fn tick(v: f64) -> String {
    let a = v.abs();
    if a >= 100.0 || a == 0.0 {
        format!("{v:.0}")
    } else if a >= 1.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.3}")
    }
}

fn esc(t: &str) -> String {
    t.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_point_is_drawn_inside_the_plot_and_text_is_escaped() {
        let c = Chart {
            title: "a < b".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            series: vec![Series { name: "s".into(), points: vec![(1.0, 2.0, "p1".into()), (3.0, 0.5, "p2".into())] }],
        };
        let svg = c.svg();
        assert!(svg.contains("a &lt; b"));
        assert_eq!(svg.matches("<circle").count(), 2);
        for cap in svg.split("cx=\"").skip(1) {
            let v: f64 = cap.split('"').next().unwrap().parse().unwrap();
            assert!((60.0..=580.0).contains(&v), "x {v} outside the plot");
        }
    }

    #[test]
    fn a_flat_or_empty_series_still_gives_a_valid_range() {
        assert_eq!(span([].into_iter()), (0.0, 1.0));
        let (lo, hi) = span([5.0, 5.0].into_iter());
        assert!(hi > lo);
    }
}
