//! `success_vs_slip.png`: the success rate against the slip level, closed loop against open loop,
//! drawn with plotters into a buffer that OpenCV writes as PNG.

use super::summary::SlipSummary;
use crate::{Error, Result};
use opencv::core::{Mat, Vec3b};
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

const WIDTH: u32 = 800;
const HEIGHT: u32 = 500;
const CLOSED_LOOP: RGBColor = RGBColor(31, 119, 180);
const OPEN_LOOP: RGBColor = RGBColor(214, 39, 40);

/// Where a sans-serif TrueType font is usually found; `INHAND_PLOT_FONT` names another.
const FONT_CANDIDATES: [&str; 6] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/System/Library/Fonts/Supplemental/Arial.ttf",
    "C:\\Windows\\Fonts\\arial.ttf",
];

/// Draws the success rate (per cent) at each slip level, one line per mode, and writes the PNG.
pub(super) fn write_success_vs_slip(path: &Path, slips: &[SlipSummary]) -> Result<()> {
    register_font()?;
    let mut rgb = vec![0u8; (WIDTH * HEIGHT * 3) as usize];
    draw(&mut rgb, slips).map_err(|e| Error::file(path, format!("cannot draw the plot: {e}")))?;
    let bgr: Vec<Vec3b> = rgb.chunks_exact(3).map(|p| Vec3b::from([p[2], p[1], p[0]])).collect();
    let image = Mat::new_rows_cols_with_data(HEIGHT as i32, WIDTH as i32, &bgr)
        .map_err(|e| Error::file(path, format!("cannot wrap the plot: {e}")))?;
    crate::perception::write_png(path, &image)
}

fn draw(rgb: &mut [u8], slips: &[SlipSummary]) -> std::result::Result<(), String> {
    let root = BitMapBackend::with_buffer(rgb, (WIDTH, HEIGHT)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let lowest = slips.iter().map(|s| s.slip).fold(f64::INFINITY, f64::min);
    let highest = slips.iter().map(|s| s.slip).fold(f64::NEG_INFINITY, f64::max);
    let (lowest, highest) = if lowest.is_finite() { (lowest, highest) } else { (0.0, 0.3) };
    let pad = ((highest - lowest) * 0.05).max(0.01);
    let runs: usize = slips.iter().map(|s| s.modes[0].runs).max().unwrap_or(0);
    let mut chart = ChartBuilder::on(&root)
        .caption(format!("Success rate against slip ({runs} runs per point and mode)"), ("sans-serif", 22))
        .margin(20)
        .x_label_area_size(45)
        .y_label_area_size(55)
        .build_cartesian_2d((lowest - pad)..(highest + pad), 0.0..105.0)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("slip: standard deviation of the relative push error")
        .y_desc("success rate (%)")
        .y_label_formatter(&|v| format!("{v:.0}"))
        .light_line_style(RGBColor(235, 235, 235))
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(|e| e.to_string())?;
    for (mode, colour) in [(0, CLOSED_LOOP), (1, OPEN_LOOP)] {
        let points: Vec<(f64, f64)> = slips.iter().map(|s| (s.slip, 100.0 * s.modes[mode].success_rate)).collect();
        let name = super::Mode::BOTH[mode].label();
        chart
            .draw_series(LineSeries::new(points.clone(), colour.stroke_width(3)))
            .map_err(|e| e.to_string())?
            .label(name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(3)));
        chart
            .draw_series(points.iter().map(|&p| Circle::new(p, 5, colour.filled())))
            .map_err(|e| e.to_string())?;
    }
    chart
        .configure_series_labels()
        .label_font(("sans-serif", 16))
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerLeft)
        .draw()
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}

/// Registers the first font found as plotters' "sans-serif" (once per process).
fn register_font() -> Result<()> {
    static REGISTERED: OnceLock<std::result::Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            let candidates: Vec<PathBuf> = std::env::var_os("INHAND_PLOT_FONT")
                .map(PathBuf::from)
                .into_iter()
                .chain(FONT_CANDIDATES.iter().map(PathBuf::from))
                .collect();
            let bytes = candidates.iter().find_map(|p| std::fs::read(p).ok()).ok_or_else(|| {
                "no TrueType font for the plot: install fonts-dejavu-core or set INHAND_PLOT_FONT to a .ttf file".to_string()
            })?;
            // The font lives as long as the process: plotters keeps a reference to it.
            let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
            plotters::style::register_font("sans-serif", FontStyle::Normal, bytes)
                .map_err(|_| "the plot's font file is not a TrueType font".to_string())
        })
        .clone()
        .map_err(Error::InvalidConfig)
}
