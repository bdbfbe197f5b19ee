//! A sweep's figures (SVG and PNG, with the fonts of [`crate::plot`]): each metric
//! against each numeric swept or derived value (`<metric>_vs_<value>`), a histogram
//! of each metric (`<metric>_histogram`), and for a sweep of exactly two grid axes and
//! no random one a heat map of each metric over the grid (`<metric>_map`). The
//! metrics drawn are `[sweep] figures` (all when it is not given); failed cases and
//! undefined values are left out.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::spec::{AxisKind, Sweep};
use super::table::Record;
use crate::error::{Error, Result};
use crate::plot::FONT;

const SIZE: (u32, u32) = (800, 500);
const BINS: usize = 20;

fn number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

fn padded(lo: f64, hi: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-12 * lo.abs().max(1.0));
    (lo - pad, hi + pad)
}

fn bounds(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    });
    padded(lo, hi)
}

type Drawn = std::result::Result<(), String>;

fn scatter<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    points: &[(f64, f64)],
    x_label: &str,
    y_label: &str,
) -> Drawn
where
    DB::ErrorType: 'static,
{
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let (x0, x1) = bounds(points.iter().map(|p| p.0));
    let (y0, y1) = bounds(points.iter().map(|p| p.1));
    let mut chart = ChartBuilder::on(&root)
        .caption(format!("{y_label} against {x_label}"), (FONT, 20))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 16))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(e)?;
    let color = RGBColor(31, 119, 180);
    chart
        .draw_series(
            points
                .iter()
                .map(|&(x, y)| Circle::new((x, y), 3, color.mix(0.7).filled())),
        )
        .map_err(e)?;
    root.present().map_err(e)
}

fn histogram<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, values: &[f64], label: &str) -> Drawn
where
    DB::ErrorType: 'static,
{
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let (x0, x1) = bounds(values.iter().copied());
    let w = (x1 - x0) / BINS as f64;
    let mut counts = [0u32; BINS];
    for &v in values {
        counts[(((v - x0) / w) as usize).min(BINS - 1)] += 1;
    }
    let top = f64::from(*counts.iter().max().unwrap_or(&1)).max(1.0) * 1.08;
    let mut chart = ChartBuilder::on(&root)
        .caption(format!("{label} over {} cases", values.len()), (FONT, 20))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, 0.0..top)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(label)
        .y_desc("cases")
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 16))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(e)?;
    let color = RGBColor(31, 119, 180);
    chart
        .draw_series(counts.iter().enumerate().map(|(i, &c)| {
            let a = x0 + i as f64 * w;
            Rectangle::new([(a, 0.0), (a + w, f64::from(c))], color.mix(0.75).filled())
        }))
        .map_err(e)?;
    root.present().map_err(e)
}

/// A heat map over an nx × ny grid: `cells[i][j]` at x index i, y index j.
fn heat_map<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    xs: &[String],
    ys: &[String],
    cells: &[Vec<Option<f64>>],
    labels: (&str, &str, &str),
) -> Drawn
where
    DB::ErrorType: 'static,
{
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let (lo, hi) = cells
        .iter()
        .flatten()
        .flatten()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    let span = if hi > lo { hi - lo } else { 1.0 };
    let (nx, ny) = (xs.len(), ys.len());
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "{} (from {lo:.4} dark to {hi:.4} light; grey: none)",
                labels.2
            ),
            (FONT, 18),
        )
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..nx as f64, 0.0..ny as f64)
        .map_err(e)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(labels.0)
        .y_desc(labels.1)
        .x_labels(nx.min(12))
        .y_labels(ny.min(12))
        .x_label_formatter(&|v| xs.get(*v as usize).cloned().unwrap_or_default())
        .y_label_formatter(&|v| ys.get(*v as usize).cloned().unwrap_or_default())
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 16))
        .draw()
        .map_err(e)?;
    chart
        .draw_series(
            (0..nx)
                .flat_map(|i| (0..ny).map(move |j| (i, j)))
                .map(|(i, j)| {
                    let color = match cells[i][j] {
                        // Viridis-like ramp from dark blue to yellow, by the value's fraction.
                        Some(v) => {
                            let f = ((v - lo) / span).clamp(0.0, 1.0);
                            RGBColor(
                                (68.0 + f * (253.0 - 68.0)) as u8,
                                (1.0 + f * (231.0 - 1.0)) as u8,
                                (84.0 + f * (37.0 - 84.0)) as u8,
                            )
                        }
                        None => RGBColor(200, 200, 200),
                    };
                    Rectangle::new(
                        [(i as f64, j as f64), (i as f64 + 1.0, j as f64 + 1.0)],
                        color.filled(),
                    )
                }),
        )
        .map_err(e)?;
    root.present().map_err(e)
}

fn both(
    out: &Path,
    name: &str,
    f: &dyn Fn(&Path, bool) -> Drawn,
    written: &mut Vec<PathBuf>,
) -> Result<()> {
    // Names of values may hold any character of a TOML key; the file name keeps
    // letters, digits and `._-`.
    let file: String = name
        .chars()
        .map(|c| {
            if c.is_alphanumeric() || "._-".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    for (ext, svg) in [("svg", true), ("png", false)] {
        let p = out.join(format!("{file}.{ext}"));
        f(&p, svg).map_err(|message| Error::Plot {
            name: name.to_owned(),
            message,
        })?;
        written.push(p);
    }
    Ok(())
}

/// Draws the figures of the sweep into `out`; returns the files.
pub fn draw(
    sweep: &Sweep,
    metrics: &[String],
    rows: &[Record],
    out: &Path,
) -> Result<Vec<PathBuf>> {
    crate::plot::register_font();
    let columns = sweep.columns();
    let chosen: Vec<usize> = (0..metrics.len())
        .filter(|&m| {
            sweep
                .figures
                .as_ref()
                .is_none_or(|f| f.iter().any(|n| n == &metrics[m]))
        })
        .collect();
    if let Some(f) = &sweep.figures {
        if let Some(n) = f.iter().find(|n| !metrics.contains(n)) {
            return Err(Error::Invalid {
                context: format!("{}: sweep.figures", sweep.file.display()),
                message: format!("no metric {n:?} (metrics: {})", metrics.join(", ")),
            });
        }
    }
    let grid = sweep.grid_axes();
    let map_axes = (grid.len() == 2 && sweep.samples == 1 && sweep.axes.len() == 2)
        .then(|| (grid[0], grid[1]));
    let mut written = Vec::new();
    for &m in &chosen {
        let name = &metrics[m];
        let ok: Vec<(&Record, f64)> = rows
            .iter()
            .filter_map(|r| r.metrics[m].filter(|x| x.is_finite()).map(|x| (r, x)))
            .collect();
        if ok.is_empty() {
            continue;
        }
        for (c, col) in columns.iter().enumerate() {
            let points: Vec<(f64, f64)> = ok
                .iter()
                .filter_map(|(r, y)| Some((number(&sweep.cases[r.index as usize].values[c])?, *y)))
                .collect();
            if points.is_empty() {
                continue;
            }
            let draw = |p: &Path, svg: bool| {
                if svg {
                    scatter(
                        SVGBackend::new(p, SIZE).into_drawing_area(),
                        &points,
                        col,
                        name,
                    )
                } else {
                    scatter(
                        BitMapBackend::new(p, SIZE).into_drawing_area(),
                        &points,
                        col,
                        name,
                    )
                }
            };
            both(out, &format!("{name}_vs_{col}"), &draw, &mut written)?;
        }
        let values: Vec<f64> = ok.iter().map(|p| p.1).collect();
        let draw = |p: &Path, svg: bool| {
            if svg {
                histogram(SVGBackend::new(p, SIZE).into_drawing_area(), &values, name)
            } else {
                histogram(
                    BitMapBackend::new(p, SIZE).into_drawing_area(),
                    &values,
                    name,
                )
            }
        };
        both(out, &format!("{name}_histogram"), &draw, &mut written)?;
        if let Some((a, b)) = map_axes {
            let (AxisKind::Values(va), AxisKind::Values(vb)) =
                (&sweep.axes[a].kind, &sweep.axes[b].kind)
            else {
                continue;
            };
            let text = |v: &toml::Value| match v {
                toml::Value::Float(x) => format!("{x}"),
                other => other.to_string(),
            };
            let xs: Vec<String> = va.iter().map(text).collect();
            let ys: Vec<String> = vb.iter().map(text).collect();
            let mut cells = vec![vec![None; ys.len()]; xs.len()];
            for r in rows {
                // Grid order: the first axis slowest.
                let (i, j) = (r.index as usize / ys.len(), r.index as usize % ys.len());
                cells[i][j] = r.metrics[m].filter(|x| x.is_finite());
            }
            let labels = (
                sweep.axes[a].name.as_str(),
                sweep.axes[b].name.as_str(),
                name.as_str(),
            );
            let draw = |p: &Path, svg: bool| {
                if svg {
                    heat_map(
                        SVGBackend::new(p, SIZE).into_drawing_area(),
                        &xs,
                        &ys,
                        &cells,
                        labels,
                    )
                } else {
                    heat_map(
                        BitMapBackend::new(p, SIZE).into_drawing_area(),
                        &xs,
                        &ys,
                        &cells,
                        labels,
                    )
                }
            };
            both(out, &format!("{name}_map"), &draw, &mut written)?;
        }
    }
    Ok(written)
}
