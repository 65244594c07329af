//! One mechanism for every figure: a [`Figure`] draws itself on any plotters backend, and
//! [`save`] writes it as PNG and SVG.
//!
//! Text in PNG files uses DejaVu Sans, embedded in the binary (`assets/fonts`), so figures look
//! the same on a machine without fonts; SVG files leave text to the viewer's fonts.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::Path;
use std::sync::Once;
use thiserror::Error;

/// A figure that could not be drawn or written.
#[derive(Debug, Error)]
pub enum RenderError {
    /// The drawing backend failed (for example, the file could not be written).
    #[error("cannot draw {path}: {message}")]
    Draw {
        /// The output file.
        path: String,
        /// The backend's message.
        message: String,
    },
}

/// Something drawn the same way as PNG and as SVG.
pub trait Figure {
    /// Width and height in pixels.
    fn size(&self) -> (u32, u32);

    /// Draws the figure on `root` (already sized).
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

/// The `Display` of a plotters drawing error, for [`Figure::draw`] implementations.
pub fn draw_err<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> String {
    e.to_string()
}

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let font: &'static [u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");
        // The embedded font is known to be valid; a failure would only lose the text.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, font);
    });
}

/// Writes `figure` to `png` and to `svg`.
pub fn save(figure: &impl Figure, png: &Path, svg: &Path) -> Result<(), RenderError> {
    register_font();
    let err = |path: &Path| {
        let path = path.display().to_string();
        move |message: String| RenderError::Draw { path: path.clone(), message }
    };
    // Each file is drawn under a temporary name with the same extension (the backends pick
    // the format from it), then renamed: a killed run never leaves half a figure.
    let (png_tmp, svg_tmp) = (temporary(png), temporary(svg));
    // The files are created here first: a folder that cannot be written is then an I/O error
    // in words ("Permission denied"), not the backends' Debug text of it.
    for (tmp, path) in [(&png_tmp, png), (&svg_tmp, svg)] {
        if let Err(e) = std::fs::File::create(tmp) {
            let _ = std::fs::remove_file(&png_tmp);
            return Err(err(path)(e.to_string()));
        }
    }
    let root = BitMapBackend::new(&png_tmp, figure.size()).into_drawing_area();
    figure.draw(&root).and_then(|()| root.present().map_err(draw_err)).map_err(err(png))?;
    drop(root);
    let root = SVGBackend::new(&svg_tmp, figure.size()).into_drawing_area();
    figure.draw(&root).and_then(|()| root.present().map_err(draw_err)).map_err(err(svg))?;
    drop(root);
    for (tmp, path) in [(&png_tmp, png), (&svg_tmp, svg)] {
        std::fs::rename(tmp, path).map_err(|e| err(path)(e.to_string()))?;
    }
    Ok(())
}

/// Draws `figure` into pixels, row-major RGB of its [`Figure::size`] (for a Python
/// environment's `render_mode="rgb_array"`).
pub fn pixels(figure: &impl Figure) -> Result<Vec<u8>, String> {
    register_font();
    let (w, h) = figure.size();
    let mut buffer = vec![0u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (w, h)).into_drawing_area();
        figure.draw(&root)?;
        root.present().map_err(draw_err)?;
    }
    Ok(buffer)
}

/// `dir/.name.tmp-PID.ext` for `dir/name.ext`.
fn temporary(path: &Path) -> std::path::PathBuf {
    let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let ext = path.extension().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp-{}.{ext}", std::process::id()))
}
