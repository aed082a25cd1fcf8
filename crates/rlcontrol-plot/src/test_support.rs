//! Fixtures and checks shared by the unit tests.

use std::ops::Range;
use std::path::{Path, PathBuf};

use crate::{HeatMap, LineChart, Result, Series, SeriesStyle, TimeSeries};

const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];

/// A fresh directory under the system's temporary directory, removed on drop.
pub(crate) struct TempDir(pub(crate) PathBuf);

impl TempDir {
    pub(crate) fn new(name: &str) -> TempDir {
        use std::sync::atomic::{AtomicUsize, Ordering};
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let unique = format!(
            "rlcontrol-plot-{name}-{}-{}",
            std::process::id(),
            COUNTER.fetch_add(1, Ordering::Relaxed)
        );
        let dir = std::env::temp_dir().join(unique);
        std::fs::create_dir_all(&dir).unwrap();
        TempDir(dir)
    }

    pub(crate) fn path(&self, file: &str) -> PathBuf {
        self.0.join(file)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A learning curve of 50 points, shifted up by `offset`, with a band of ±0.1 if `band`.
pub(crate) fn series(label: &str, offset: f64, band: bool) -> Series {
    let x: Vec<f64> = (0..50).map(f64::from).collect();
    let mean: Vec<f64> = x.iter().map(|x| offset + (x / 10.0).tanh()).collect();
    let band = band.then(|| {
        (
            mean.iter().map(|m| m - 0.1).collect(),
            mean.iter().map(|m| m + 0.1).collect(),
        )
    });
    Series {
        label: label.into(),
        x,
        mean,
        band,
        style: SeriesStyle::Line,
    }
}

/// Two curves, the first with a band.
pub(crate) fn line_chart() -> LineChart {
    LineChart {
        title: "Learning curves".into(),
        x_label: "episode".into(),
        y_label: "return".into(),
        series: vec![series("Q-learning", 0.0, true), series("SARSA", 0.5, false)],
        log_y: false,
    }
}

/// sin(x)·cos(y) on a 30 × 20 grid.
pub(crate) fn heat_map() -> HeatMap {
    let x: Vec<f64> = (0..30).map(|i| -3.0 + 0.2 * f64::from(i)).collect();
    let y: Vec<f64> = (0..20).map(|i| -2.0 + 0.2 * f64::from(i)).collect();
    let values = y
        .iter()
        .map(|y| x.iter().map(|x| x.sin() * y.cos()).collect())
        .collect();
    HeatMap {
        title: "Greedy policy".into(),
        x_label: "angle".into(),
        y_label: "velocity".into(),
        x,
        y,
        values,
        colorbar_label: "action".into(),
        y_downward: false,
        marks: Vec::new(),
    }
}

/// Three panels of 100 samples, the last constant.
pub(crate) fn time_series() -> TimeSeries {
    let time: Vec<f64> = (0..100).map(|i| 0.05 * f64::from(i)).collect();
    let panels = vec![
        ("angle".to_string(), time.iter().map(|t| t.cos()).collect()),
        (
            "velocity".to_string(),
            time.iter().map(|t| -t.sin()).collect(),
        ),
        ("input".to_string(), vec![3.0; time.len()]),
    ];
    TimeSeries {
        title: "Swing-up trajectory".into(),
        time,
        time_label: "time [s]".into(),
        panels,
        angles: vec![0],
    }
}

/// Checks that `path` holds an SVG document containing `texts`.
pub(crate) fn check_svg(path: &Path, texts: &[&str]) {
    let svg = std::fs::read_to_string(path).unwrap();
    assert!(
        svg.starts_with("<svg") || svg.starts_with("<?xml"),
        "{svg:.80}"
    );
    for text in texts {
        assert!(svg.contains(text), "{} lacks {text:?}", path.display());
    }
}

/// Checks that `path` holds a PNG file.
pub(crate) fn check_png(path: &Path) {
    let png = std::fs::read(path).unwrap();
    assert!(
        png.len() > PNG_SIGNATURE.len(),
        "{} is empty",
        path.display()
    );
    assert_eq!(png[..8], PNG_SIGNATURE, "{}", path.display());
}

/// Whether the pixels of rows `rows` are not all the same colour.
pub(crate) fn varied(pixels: &[u8], width: u32, rows: Range<u32>) -> bool {
    let row_bytes = width as usize * 3;
    let strip = &pixels[rows.start as usize * row_bytes..rows.end as usize * row_bytes];
    let first = &strip[..3];
    strip.chunks(3).any(|p| p != first)
}

/// The message of an expected error, checked to be one line.
pub(crate) fn error(result: Result<()>) -> String {
    let message = result.unwrap_err().to_string();
    assert!(!message.contains('\n'), "{message:?}");
    message
}
