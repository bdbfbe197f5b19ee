//! Figures as SVG and PNG, drawn with plotters from the runs' CSV files.
//!
//! Text is rendered with DejaVu Sans, embedded from the `dejavu` crate and registered
//! with plotters' `ab_glyph` backend, so the PNGs have readable labels on any machine,
//! with no dependency on system fonts.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::{Error, Result};
use crate::metrics::read_columns;
use crate::scenario::FigureSpec;

pub(crate) const FONT: &str = "sans-serif";
const MAX_POINTS: usize = 4000;
const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(23, 190, 207),
];

pub(crate) fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The embedded font is a valid TrueType file; failing here would be a bug in
        // the dependency, and plotters would then report a font error per figure.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
    });
}

/// One curve, split into segments where it has gaps.
struct Curve {
    label: String,
    segments: Vec<Vec<(f64, f64)>>,
}

/// The columns of the runs' CSVs that a scenario's figures draw, each run's CSV read
/// once for all of them (a figure per series read it again: seven passes over the
/// paper's runs, a fifth of its whole process).
pub struct RunColumns {
    by_run: BTreeMap<String, RunRead>,
}

/// What [`RunColumns`] holds of the runs at most: their CSVs' bytes in all. Beyond, the
/// runs left out are read per series as before, so that a long scenario does not hold
/// every column of every run at once (a CSV field takes at least two bytes, a value
/// read eight: at most four times this, as the columns read are some of the CSV's).
pub const RUN_COLUMNS_CSV_BYTES: u64 = 64 << 20;

/// One run's `time`, the names of the columns read and their values.
struct RunRead {
    time: Vec<f64>,
    names: Vec<String>,
    data: Vec<Vec<f64>>,
}

/// A run's `time` and some of its columns, borrowed from [`RunColumns`] or read.
type Columns<'c> = (Cow<'c, [f64]>, Vec<Cow<'c, [f64]>>);

impl RunColumns {
    /// Reads, from each run's CSV, every column that `figures` draw from it, while the
    /// CSVs read stay within [`RUN_COLUMNS_CSV_BYTES`]. A run whose columns cannot all
    /// be read is left out: its figures then read their own and report what is wrong in
    /// their own name.
    pub fn read<'a>(figures: &'a [FigureSpec], csv_of_run: &BTreeMap<String, PathBuf>) -> Self {
        let mut wanted: BTreeMap<&str, Vec<&str>> = BTreeMap::new();
        let mut want = |run: &'a str, name: &'a str| {
            if csv_of_run.contains_key(run) {
                let names = wanted.entry(run).or_default();
                if !names.contains(&name) {
                    names.push(name);
                }
            }
        };
        for f in figures {
            for s in &f.series {
                want(&s.run, &s.signal);
                if let Some(r) = &s.relative_error_to {
                    want(&s.run, r);
                }
            }
            if let Some(m) = &f.mark_jumps {
                want(&m.run, &m.signal);
            }
        }
        let mut bytes = 0u64;
        let by_run = wanted
            .into_iter()
            .filter_map(|(run, names)| {
                let csv = &csv_of_run[run];
                bytes = bytes.saturating_add(std::fs::metadata(csv).ok()?.len());
                if bytes > RUN_COLUMNS_CSV_BYTES {
                    return None;
                }
                let (time, data) = read_columns(csv, &names).ok()?;
                let names = names.into_iter().map(str::to_owned).collect();
                Some((run.to_owned(), RunRead { time, names, data }))
            })
            .collect();
        RunColumns { by_run }
    }

    /// `time` and the columns `names` of `run` (its CSV `csv`): borrowed from what was
    /// read, or read from the CSV when they were not.
    fn columns(&self, run: &str, csv: &Path, names: &[&str]) -> Result<Columns<'_>> {
        if let Some(read) = self.by_run.get(run) {
            let found: Option<Vec<Cow<'_, [f64]>>> = names
                .iter()
                .map(|n| {
                    let k = read.names.iter().position(|h| h == n)?;
                    Some(Cow::Borrowed(read.data[k].as_slice()))
                })
                .collect();
            if let Some(found) = found {
                return Ok((Cow::Borrowed(read.time.as_slice()), found));
            }
        }
        let (time, data) = read_columns(csv, names)?;
        Ok((Cow::Owned(time), data.into_iter().map(Cow::Owned).collect()))
    }
}

fn load_curves(
    spec: &FigureSpec,
    csv_of_run: &BTreeMap<String, PathBuf>,
    columns: &RunColumns,
) -> Result<Vec<Curve>> {
    let mut curves = Vec::new();
    for s in &spec.series {
        let err = |message: String| Error::Plot {
            name: spec.name.clone(),
            message,
        };
        let csv = csv_of_run
            .get(&s.run)
            .ok_or_else(|| err(format!("series {:?}: no run {:?}", s.label, s.run)))?;
        let mut names = vec![s.signal.as_str()];
        if let Some(r) = &s.relative_error_to {
            names.push(r);
        }
        let (time, data) = columns
            .columns(&s.run, csv, &names)
            .map_err(|e| err(e.to_string()))?;
        let after = s.after.unwrap_or(f64::NEG_INFINITY);
        let values: Vec<Option<f64>> = match &s.relative_error_to {
            None => data[0].iter().map(|&v| Some(v)).collect(),
            Some(_) => {
                let (sig, r): (&[f64], &[f64]) = (&data[0], &data[1]);
                let max = r
                    .iter()
                    .zip(time.iter())
                    .filter(|(_, &t)| t >= after)
                    .map(|(v, _)| v.abs())
                    .fold(0.0, f64::max);
                let frac = s.min_fraction.unwrap_or(0.0);
                sig.iter()
                    .zip(r)
                    .map(|(&e, &r)| {
                        (r != 0.0 && r.abs() >= frac * max).then(|| 100.0 * (r - e) / r)
                    })
                    .collect()
            }
        };
        // Thin the curve to at most MAX_POINTS inside the time range drawn.
        let [x_lo, x_hi] = spec.x_range.unwrap_or([f64::NEG_INFINITY, f64::INFINITY]);
        let shown: Vec<usize> = (0..time.len())
            .filter(|&i| (x_lo..=x_hi).contains(&time[i]))
            .collect();
        let stride = shown.len().div_ceil(MAX_POINTS).max(1);
        let mut segments = vec![Vec::new()];
        for i in shown.into_iter().step_by(stride) {
            // Outside a fixed y range a point is left out (a gap), not clamped to the frame.
            let in_range = |v: f64| spec.y_range.is_none_or(|[a, b]| (a..=b).contains(&v));
            match values[i].filter(|&v| v.is_finite() && time[i] >= after && in_range(v)) {
                Some(v) => segments.last_mut().expect("non-empty").push((time[i], v)),
                None => {
                    if !segments.last().expect("non-empty").is_empty() {
                        segments.push(Vec::new());
                    }
                }
            }
        }
        segments.retain(|s| !s.is_empty());
        curves.push(Curve {
            label: s.label.clone(),
            segments,
        });
    }
    Ok(curves)
}

/// Times of the jump marks (see [`crate::scenario::JumpMarks`]).
fn load_marks(
    spec: &FigureSpec,
    csv_of_run: &BTreeMap<String, PathBuf>,
    columns: &RunColumns,
) -> Result<Vec<f64>> {
    let Some(m) = &spec.mark_jumps else {
        return Ok(Vec::new());
    };
    let err = |message: String| Error::Plot {
        name: spec.name.clone(),
        message,
    };
    let csv = csv_of_run
        .get(&m.run)
        .ok_or_else(|| err(format!("mark_jumps: no run {:?}", m.run)))?;
    let (time, data) = columns
        .columns(&m.run, csv, &[m.signal.as_str()])
        .map_err(|e| err(e.to_string()))?;
    Ok(crate::metrics::jump_indices(&data[0], m.threshold)
        .into_iter()
        .map(|i| time[i])
        .collect())
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    spec: &FigureSpec,
    curves: &[Curve],
    marks: &[f64],
) -> std::result::Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let pts = || curves.iter().flat_map(|c| c.segments.iter().flatten());
    let (mut x0, mut x1) = pts().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
        (a.min(p.0), b.max(p.0))
    });
    let (mut y0, mut y1) = match spec.y_range {
        Some([a, b]) => (a, b),
        None => pts().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.1), b.max(p.1))
        }),
    };
    if let Some([a, b]) = spec.x_range {
        (x0, x1) = (a, b);
    }
    if !x0.is_finite() {
        (x0, x1) = (0.0, 1.0);
    }
    if !y0.is_finite() {
        (y0, y1) = (-1.0, 1.0);
    }
    if spec.y_range.is_none() {
        let pad = ((y1 - y0) * 0.05).max(1e-9);
        (y0, y1) = (y0 - pad, y1 + pad);
    }
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    let mut chart = ChartBuilder::on(&root)
        .caption(&spec.title, (FONT, 22))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(spec.x_label.as_deref().unwrap_or("time (s)"))
        .y_desc(&spec.y_label)
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 16))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(e)?;
    // Jump marks first, so the curves are drawn over them.
    let mark_style = ShapeStyle::from(&RGBColor(120, 120, 120).mix(0.7)).stroke_width(1);
    for (j, &t) in marks.iter().filter(|t| (x0..=x1).contains(*t)).enumerate() {
        let series = chart
            .draw_series(LineSeries::new([(t, y0), (t, y1)], mark_style))
            .map_err(e)?;
        if j == 0 {
            let label = spec.mark_jumps.as_ref().map_or("", |m| m.label.as_str());
            series
                .label(label.to_owned())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], mark_style));
        }
    }
    for (k, c) in curves.iter().enumerate() {
        let color = COLORS[k % COLORS.len()];
        let style = ShapeStyle::from(&color).stroke_width(2);
        for (j, seg) in c.segments.iter().enumerate() {
            let series = chart
                .draw_series(LineSeries::new(seg.iter().copied(), style))
                .map_err(e)?;
            if j == 0 {
                series
                    .label(c.label.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
            }
        }
    }
    chart
        .configure_series_labels()
        .label_font((FONT, 14))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(e)?;
    root.present().map_err(e)?;
    Ok(())
}

/// Draws `spec` into `out/<name>.svg` and `out/<name>.png`; returns both paths.
pub fn render(
    spec: &FigureSpec,
    csv_of_run: &BTreeMap<String, PathBuf>,
    columns: &RunColumns,
    out: &Path,
) -> Result<Vec<PathBuf>> {
    register_font();
    let curves = load_curves(spec, csv_of_run, columns)?;
    let marks = load_marks(spec, csv_of_run, columns)?;
    let err = |message: String| Error::Plot {
        name: spec.name.clone(),
        message,
    };
    let svg = out.join(format!("{}.svg", spec.name));
    let png = out.join(format!("{}.png", spec.name));
    draw(
        SVGBackend::new(&svg, (900, 540)).into_drawing_area(),
        spec,
        &curves,
        &marks,
    )
    .map_err(err)?;
    draw(
        BitMapBackend::new(&png, (900, 540)).into_drawing_area(),
        spec,
        &curves,
        &marks,
    )
    .map_err(err)?;
    Ok(vec![svg, png])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::SeriesSpec;

    fn series(run: &str, signal: &str, relative_to: Option<&str>) -> SeriesSpec {
        SeriesSpec {
            run: run.into(),
            signal: signal.into(),
            relative_error_to: relative_to.map(Into::into),
            min_fraction: None,
            after: None,
            label: signal.into(),
        }
    }

    fn figure(series: Vec<SeriesSpec>) -> FigureSpec {
        FigureSpec {
            name: "f".into(),
            title: "f".into(),
            y_label: "y".into(),
            x_label: None,
            y_range: None,
            x_range: None,
            series,
            mark_jumps: None,
        }
    }

    /// `columns` as owned vectors, and whether they came from what was read once.
    fn owned(c: Columns<'_>) -> ((Vec<f64>, Vec<Vec<f64>>), bool) {
        let kept = matches!(c.0, Cow::Borrowed(_));
        let (time, data) = c;
        (
            (
                time.into_owned(),
                data.into_iter().map(Cow::into_owned).collect(),
            ),
            kept,
        )
    }

    #[test]
    fn the_columns_read_once_are_those_each_figure_would_read() {
        let dir = tempfile::tempdir().unwrap();
        let (r1, r2) = (dir.path().join("r1.csv"), dir.path().join("r2.csv"));
        std::fs::write(&r1, "time,a,b,c,j\n0,1,2,3,0\n0.5,4,5,6,1\n1,7,8,9,1\n").unwrap();
        std::fs::write(&r2, "time,a\n0,-1\n1,-2\n").unwrap();
        let csv_of_run: BTreeMap<String, PathBuf> = [
            ("r1".to_string(), r1.clone()),
            ("r2".to_string(), r2.clone()),
        ]
        .into();
        let mut marked = figure(vec![series("r1", "b", None), series("r1", "a", None)]);
        marked.mark_jumps = Some(crate::scenario::JumpMarks {
            run: "r1".into(),
            signal: "j".into(),
            threshold: 0.5,
            label: "jump".into(),
        });
        let figures = [
            figure(vec![series("r1", "a", Some("c")), series("r2", "a", None)]),
            marked,
        ];
        let columns = RunColumns::read(&figures, &csv_of_run);
        // One read per run, of every column its figures draw, each once.
        assert_eq!(columns.by_run["r1"].names, ["a", "c", "b", "j"]);
        assert_eq!(columns.by_run["r2"].names, ["a"]);
        for (run, csv, names) in [
            ("r1", &r1, vec!["b", "a"]),
            ("r1", &r1, vec!["j"]),
            ("r2", &r2, vec!["a"]),
        ] {
            let (got, kept) = owned(columns.columns(run, csv, &names).unwrap());
            assert!(kept, "{run} {names:?}: read again");
            assert_eq!(
                got,
                read_columns(csv.as_path(), &names).unwrap(),
                "{run} {names:?}"
            );
        }
        // The jump marks of the figure are those of its own read.
        assert_eq!(
            load_marks(&figures[1], &csv_of_run, &columns).unwrap(),
            [0.5]
        );
        // A column no figure asked for is read from the CSV.
        let (got, kept) = owned(columns.columns("r1", &r1, &["c", "time"]).unwrap());
        assert!(!kept);
        assert_eq!(got, read_columns(r1.as_path(), &["c", "time"]).unwrap());
    }

    #[test]
    fn a_run_with_a_column_it_lacks_is_read_per_figure_and_named_there() {
        // One figure names a column r1 lacks, another draws good columns of r1: the run
        // is left out, the good figure reads its columns itself, the bad one reports
        // the error read_columns gives.
        let dir = tempfile::tempdir().unwrap();
        let r1 = dir.path().join("r1.csv");
        std::fs::write(&r1, "time,a\n0,1\n1,2\n").unwrap();
        let csv_of_run: BTreeMap<String, PathBuf> = [("r1".to_string(), r1.clone())].into();
        let figures = [
            figure(vec![series("r1", "a", None)]),
            figure(vec![series("r1", "nope", None)]),
        ];
        let columns = RunColumns::read(&figures, &csv_of_run);
        assert!(columns.by_run.is_empty());
        let (got, kept) = owned(columns.columns("r1", &r1, &["a"]).unwrap());
        assert!(!kept);
        assert_eq!(got, read_columns(r1.as_path(), &["a"]).unwrap());
        let curves = load_curves(&figures[0], &csv_of_run, &columns).unwrap();
        assert_eq!(curves[0].segments, [vec![(0.0, 1.0), (1.0, 2.0)]]);
        let e = match load_curves(&figures[1], &csv_of_run, &columns) {
            Err(e) => e.to_string(),
            Ok(_) => panic!("a column the CSV lacks was drawn"),
        };
        let direct = read_columns(r1.as_path(), &["nope"])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(&direct) && e.contains("no column \"nope\""),
            "{e}"
        );
    }
}
