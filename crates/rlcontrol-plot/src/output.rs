//! Output: the format from the file extension, the bundled font, rendering a figure to SVG text
//! or RGB pixels in memory, PNG encoding and the atomic file write.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::sync::atomic::{AtomicUsize, Ordering};

use image::ImageEncoder;
use image::codecs::png::PngEncoder;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::register_font;

use crate::error::{PlotError, Result, drawing, one_line};
use crate::style::FONT_FAMILY;

/// DejaVu Sans 2.37.
const FONT_BYTES: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// A file format, chosen by the file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Format {
    Svg,
    Png,
}

/// The file extensions the `write_*` functions accept (in any case), one per format.
pub const EXTENSIONS: [&str; 2] = ["svg", "png"];

/// The format named by `path`'s extension (in any case).
pub(crate) fn format_of(path: &Path) -> Result<Format> {
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match extension.as_deref() {
        Some("svg") => Ok(Format::Svg),
        Some("png") => Ok(Format::Png),
        _ => Err(PlotError::UnsupportedFormat {
            path: path.to_path_buf(),
        }),
    }
}

/// Registers the bundled font once; later calls return the first call's outcome.
fn ensure_font() -> Result<()> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let registered = *REGISTERED
        .get_or_init(|| register_font(FONT_FAMILY, FontStyle::Normal, FONT_BYTES).is_ok());
    if registered {
        Ok(())
    } else {
        Err(PlotError::Font)
    }
}

/// A validated plot, ready to draw on any backend.
pub(crate) trait Figure {
    /// Width and height in pixels.
    fn size(&self) -> (u32, u32);
    /// Draws the whole figure on `root`.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>;
}

/// Renders `figure` in `format` and writes it to `path` atomically.
pub(crate) fn write_figure(figure: &impl Figure, format: Format, path: &Path) -> Result<()> {
    let bytes = match format {
        Format::Svg => render_svg(figure)?.into_bytes(),
        Format::Png => encode_png(&render_rgb(figure)?, figure.size())?,
    };
    write_atomically(path, &bytes)
}

/// The figure as an SVG document.
pub(crate) fn render_svg(figure: &impl Figure) -> Result<String> {
    ensure_font()?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, figure.size()).into_drawing_area();
        figure.draw(&root)?;
        root.present().map_err(drawing)?;
    }
    Ok(svg)
}

/// The figure as 8-bit RGB pixels, row by row.
pub(crate) fn render_rgb(figure: &impl Figure) -> Result<Vec<u8>> {
    ensure_font()?;
    let (width, height) = figure.size();
    let mut pixels = vec![0u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, (width, height)).into_drawing_area();
        figure.draw(&root)?;
        root.present().map_err(drawing)?;
    }
    Ok(pixels)
}

/// RGB pixels as a PNG file's bytes, encoded as plotters' bitmap backend saves them.
fn encode_png(pixels: &[u8], (width, height): (u32, u32)) -> Result<Vec<u8>> {
    let mut png = Vec::new();
    PngEncoder::new(&mut png)
        .write_image(pixels, width, height, image::ColorType::Rgb8)
        .map_err(|e| PlotError::Drawing(format!("PNG encoding: {}", one_line(&e.to_string()))))?;
    Ok(png)
}

/// Writes `bytes` to `path` through a temporary file in the same directory
/// (`.<name>.tmp-<process id>-<count>`) that is then renamed over `path`, so that readers see
/// the old file or the new one, never a part of one. An existing file is replaced; on failure
/// the temporary file is removed and `path` is left as it was.
pub(crate) fn write_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    let failed = |source| PlotError::Io {
        path: path.to_path_buf(),
        source,
    };
    let temporary = temporary_path(path).ok_or_else(|| {
        failed(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "the path has no file name",
        ))
    })?;
    let written = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&temporary)
        .map_err(failed)
        .and_then(|mut file| {
            let outcome = file.write_all(bytes).map_err(failed);
            drop(file);
            outcome.and_then(|()| std::fs::rename(&temporary, path).map_err(failed))
        });
    if written.is_err() {
        // The file may not exist (creating it failed); there is nothing else to do.
        let _ = std::fs::remove_file(&temporary);
    }
    written
}

/// A temporary file name next to `path`, unique within this process.
fn temporary_path(path: &Path) -> Option<PathBuf> {
    static COUNT: AtomicUsize = AtomicUsize::new(0);
    let name = path.file_name()?.to_string_lossy();
    let count = COUNT.fetch_add(1, Ordering::Relaxed);
    let temporary = format!(".{name}.tmp-{}-{count}", std::process::id());
    Some(path.with_file_name(temporary))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::line_chart::plan_line_chart;
    use crate::style::TITLE_HEIGHT;
    use crate::test_support::*;
    use crate::{LineChart, write_heat_map, write_line_chart, write_time_series};

    #[test]
    fn png_text_is_drawn() {
        // The title strip holds only the title: if the font did not render, it would be blank.
        let chart = line_chart();
        let plan = plan_line_chart(&chart).unwrap();
        let (width, _) = plan.size();
        let pixels = render_rgb(&plan).unwrap();
        assert!(varied(&pixels, width, 0..TITLE_HEIGHT - 10));
        // The same without a title: the top rows stay white.
        let untitled = LineChart {
            title: String::new(),
            ..line_chart()
        };
        let plan = plan_line_chart(&untitled).unwrap();
        let pixels = render_rgb(&plan).unwrap();
        assert!(!varied(&pixels, width, 0..10));
    }

    #[test]
    fn every_listed_extension_has_a_format() {
        for extension in EXTENSIONS {
            let upper = extension.to_ascii_uppercase();
            assert!(format_of(Path::new(&format!("plot.{extension}"))).is_ok());
            assert!(format_of(Path::new(&format!("plot.{upper}"))).is_ok());
        }
    }

    #[test]
    fn unknown_extension_is_an_error() {
        let dir = TempDir::new("ext");
        for file in ["plot.pdf", "plot", "plot.svg.txt"] {
            let path = dir.path(file);
            let message = error(write_line_chart(&line_chart(), &path));
            assert!(message.contains(&path.display().to_string()), "{message}");
            assert!(
                message.contains(".svg") && message.contains(".png"),
                "{message}"
            );
            error(write_heat_map(&heat_map(), &path));
            error(write_time_series(&time_series(), &path));
            assert!(!path.exists());
        }
    }

    #[test]
    fn unwritable_path_is_an_error_naming_it() {
        let dir = TempDir::new("unwritable");
        for file in ["missing/plot.svg", "missing/plot.png"] {
            let path = dir.path(file);
            let message = error(write_line_chart(&line_chart(), &path));
            assert!(message.contains(&path.display().to_string()), "{message}");
            error(write_heat_map(&heat_map(), &path));
            error(write_time_series(&time_series(), &path));
        }
    }

    /// The names in `dir`, sorted.
    fn listing(dir: &TempDir) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(&dir.0)
            .unwrap()
            .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn files_are_replaced_whole_and_leave_no_temporary_file() {
        let dir = TempDir::new("atomic");
        let path = dir.path("curves.svg");
        std::fs::write(&path, "old").unwrap();
        write_line_chart(&line_chart(), &path).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        assert_eq!(svg, crate::line_chart_svg(&line_chart()).unwrap());
        write_line_chart(&line_chart(), &dir.path("curves.PNG")).unwrap();
        check_png(&dir.path("curves.PNG"));
        assert_eq!(listing(&dir), ["curves.PNG", "curves.svg"]);

        // A failed rename (onto a directory) leaves the directory and no temporary file.
        let blocked = dir.path("blocked.svg");
        std::fs::create_dir(&blocked).unwrap();
        let message = error(write_line_chart(&line_chart(), &blocked));
        assert!(message.contains("blocked.svg"), "{message}");
        assert!(blocked.is_dir());
        assert_eq!(listing(&dir), ["blocked.svg", "curves.PNG", "curves.svg"]);
    }

    #[test]
    fn io_errors_keep_their_source() {
        let dir = TempDir::new("source");
        let path = dir.path("missing/plot.svg");
        let e = write_line_chart(&line_chart(), &path).unwrap_err();
        let PlotError::Io { path: named, .. } = &e else {
            panic!("{e:?}");
        };
        assert_eq!(named, &path);
        let source = std::error::Error::source(&e).unwrap();
        let io = source.downcast_ref::<std::io::Error>().unwrap();
        assert_eq!(io.kind(), std::io::ErrorKind::NotFound);
    }
}
