//! The data of a bench chart: title, axis labels, one series of labelled points per line,
//! written as JSON. scripts/charts/draw.py (matplotlib) draws the SVG and PNG beside it;
//! [`Chart::write`] runs it when python3 with matplotlib is there and otherwise prints the
//! command.

use raybeat_core::Error;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

#[derive(Serialize, Deserialize, Debug, Clone, PartialEq)]
pub struct Point {
    pub x: f64,
    pub y: f64,
    /// e.g. the setting that produced the point
    pub label: String,
}

#[derive(Serialize, Deserialize, Debug, Clone, PartialEq)]
pub struct Series {
    pub name: String,
    pub points: Vec<Point>,
}

#[derive(Serialize, Deserialize, Debug, Clone, PartialEq)]
pub struct Chart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    /// What the point labels are (the title of the chart's marker key).
    pub label_name: String,
    /// The command that produced the data.
    pub source: String,
    pub series: Vec<Series>,
}

/// scripts/charts/draw.py in this checkout.
pub fn draw_script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scripts/charts/draw.py")
}

/// The data file for `--chart PATH`: PATH with the extension .json (so an old `F.svg` still works).
pub fn data_path(path: &Path) -> PathBuf {
    path.with_extension("json")
}

/// The command line that produced this run, for a chart's `source`.
/// The program is named by its file name and absolute paths by theirs, so that committed
/// data files name no folder of the machine that made them.
pub fn this_command() -> String {
    std::env::args()
        .enumerate()
        .map(|(i, a)| {
            let p = Path::new(&a);
            if i == 0 || p.is_absolute() {
                p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or(a)
            } else {
                a
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

impl Chart {
    /// Writes the data to [`data_path`]`(path)` and returns that path.
    pub fn write_data(&self, path: &Path) -> raybeat_core::Result<PathBuf> {
        let path = data_path(path);
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| Error::user_file(dir, e))?;
        }
        let mut text = serde_json::to_string_pretty(self).expect("a chart serializes");
        text.push('\n');
        std::fs::write(&path, text).map_err(|e| Error::user_file(&path, e))?;
        Ok(path)
    }

    /// Writes the data, then draws it with scripts/charts/draw.py (SVG and PNG beside the
    /// data) if python3 and matplotlib are there; otherwise prints the command to run. Only
    /// a failure to write the data is an error.
    pub fn write(&self, path: &Path) -> raybeat_core::Result<()> {
        let data = self.write_data(path)?;
        println!("chart data: {}", data.display());
        let script = draw_script();
        let drawn = std::process::Command::new("python3").arg(&script).arg(&data).status();
        match drawn {
            Ok(s) if s.success() => {}
            _ => println!("chart not drawn (needs python3 with matplotlib: pip install -r scripts/requirements.txt); to draw it: python3 {} {}", script.display(), data.display()),
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chart() -> Chart {
        Chart {
            title: "a < b \"quoted\"".into(),
            x_label: "ms per frame".into(),
            y_label: "error".into(),
            label_name: "max steps".into(),
            source: "raybeat bench render --sweep menger".into(),
            series: vec![
                Series { name: "hit 2 px".into(), points: vec![Point { x: 1537.2, y: 44.905, label: "32".into() }, Point { x: 1739.3, y: 44.862, label: "64".into() }] },
                Series { name: "hit 1 px".into(), points: vec![Point { x: 1698.4, y: 0.0, label: "32".into() }, Point { x: 1e-9, y: -3.5, label: "64".into() }] },
            ],
        }
    }

    #[test]
    fn the_data_file_round_trips_and_holds_every_point() {
        let dir = tempfile::tempdir().unwrap();
        // An old-style .svg name still gets the data file, in a folder that did not exist.
        let written = chart().write_data(&dir.path().join("charts/c.svg")).unwrap();
        assert_eq!(written, dir.path().join("charts/c.json"));
        let text = std::fs::read_to_string(&written).unwrap();
        let back: Chart = serde_json::from_str(&text).unwrap();
        assert_eq!(back, chart());
        // What draw.py reads: every point of every series with x, y and its label.
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        let pts: Vec<(f64, f64, &str)> = v["series"]
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|s| s["points"].as_array().unwrap())
            .map(|p| (p["x"].as_f64().unwrap(), p["y"].as_f64().unwrap(), p["label"].as_str().unwrap()))
            .collect();
        assert_eq!(pts, vec![(1537.2, 44.905, "32"), (1739.3, 44.862, "64"), (1698.4, 0.0, "32"), (1e-9, -3.5, "64")]);
        assert_eq!(v["series"][1]["name"], "hit 1 px");
    }

    #[test]
    fn the_committed_docs_charts_parse_as_chart_data() {
        let docs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/charts");
        let read = |name: &str| -> Chart { serde_json::from_str(&std::fs::read_to_string(docs.join(name)).unwrap()).unwrap() };
        let c = read("fpga-fidelity-vs-ff.json");
        assert_eq!(c.series.iter().map(|s| s.points.len()).sum::<usize>(), 24);
        assert!(c.series.iter().flat_map(|s| &s.points).all(|p| p.x.is_finite() && p.y.is_finite()));
        // The renderer's speed-against-accuracy charts (raybeat bench render --quality): one
        // per scene of the targets, each with a point per quality level.
        for scene in ["menger", "lattice", "synthwave"] {
            let c = read(&format!("render-speed-vs-flip-{scene}.json"));
            assert!(c.series.iter().flat_map(|s| &s.points).all(|p| p.x > 0.0 && p.y.is_finite() && p.y >= 0.0), "{scene}");
            let levels: Vec<&str> = c.series.iter().find(|s| s.name == "level").unwrap().points.iter().map(|p| p.label.as_str()).collect();
            assert_eq!(levels, raybeat_render::LEVELS.iter().map(|(n, _)| *n).collect::<Vec<_>>(), "{scene}");
        }
    }

    /// draw.py draws SVG and PNG beside the data; skipped where python3 with matplotlib is
    /// missing (scripts/test.sh installs it from scripts/requirements.txt).
    #[test]
    fn the_draw_script_writes_svg_and_png_beside_the_data() {
        let ok = std::process::Command::new("python3").args(["-c", "import matplotlib"]).output().map(|o| o.status.success()).unwrap_or(false);
        if !ok {
            eprintln!("skipped: python3 with matplotlib not found");
            return;
        }
        let dir = tempfile::tempdir().unwrap();
        let data = chart().write_data(&dir.path().join("c.json")).unwrap();
        let out = std::process::Command::new("python3").arg(draw_script()).arg(&data).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let svg = std::fs::read_to_string(dir.path().join("c.svg")).unwrap();
        assert!(svg.contains("<svg"));
        let png = std::fs::read(dir.path().join("c.png")).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    }
}
