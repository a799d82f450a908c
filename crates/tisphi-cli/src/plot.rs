//! `tisphi plot`: the probe and body time series of a run (`probes.csv`, `bodies.csv`) drawn
//! with plotters, one chart per quantity with labelled axes and units, other runs overlaid
//! (`--compare`) and reference data (`--reference`), so that a validation or a parameter study
//! is one command.

use crate::render::{label_of, register_font};
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// A table read from a CSV file with a header row.
pub struct Table {
    /// Column names.
    pub header: Vec<String>,
    /// Rows of raw fields.
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// Reads `path`; an error names the file and the line.
    pub fn read(path: &Path) -> Result<Table, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let mut lines = text.lines().filter(|l| !l.trim().is_empty());
        let header: Vec<String> = lines
            .next()
            .ok_or_else(|| format!("{}: empty", path.display()))?
            .split(',')
            .map(|s| s.trim().to_string())
            .collect();
        let rows: Vec<Vec<String>> = lines
            .map(|l| l.split(',').map(|s| s.trim().to_string()).collect())
            .collect();
        if let Some(k) = rows.iter().position(|r| r.len() != header.len()) {
            return Err(format!(
                "{}: line {} has {} fields, the header {}",
                path.display(),
                k + 2,
                rows[k].len(),
                header.len()
            ));
        }
        Ok(Table { header, rows })
    }

    /// The column `name` as numbers, over the rows that pass `keep`.
    pub fn column(&self, name: &str, keep: impl Fn(&[String]) -> bool) -> Option<Vec<f64>> {
        let c = self.header.iter().position(|h| h == name)?;
        Some(
            self.rows
                .iter()
                .filter(|r| keep(r))
                .map(|r| r[c].parse().unwrap_or(f64::NAN))
                .collect(),
        )
    }
}

/// One line on a chart.
pub struct Series {
    /// Legend.
    pub label: String,
    /// (time, value) points.
    pub points: Vec<(f64, f64)>,
    /// Markers only (reference data) instead of a line.
    pub markers: bool,
}

/// A chart: its file stem, title, y label and lines.
pub struct Chart {
    /// File stem of the PNG.
    pub stem: String,
    /// Title.
    pub title: String,
    /// The quantity and its unit, for the y axis.
    pub y_label: String,
    /// Lines.
    pub series: Vec<Series>,
}

/// The unit of a probe from the run's scene (`run.json`), by its column name.
fn probe_units(out: &Path) -> std::collections::BTreeMap<String, String> {
    let mut units = std::collections::BTreeMap::new();
    let Some(json) = std::fs::read_to_string(out.join("run.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
    else {
        return units;
    };
    let per_metre = json["scene"]["simulation"]["dimension"].as_u64() == Some(2);
    for p in json["scene"]["probes"].as_array().into_iter().flatten() {
        let name = p["name"].as_str().unwrap_or_default().to_string();
        let unit =
            match (
                p["type"].as_str(),
                p["quantity"].as_str(),
                p["field"].as_str(),
            ) {
                (Some("global"), Some(q), _) => {
                    match q {
                        "kinetic_energy" | "potential_energy" | "mechanical_energy" => {
                            if per_metre { "J/m" } else { "J" }
                        }
                        "max_speed" => "m/s",
                        _ => "m",
                    }
                    .to_string()
                }
                (_, _, Some(f)) => label_of(f).1.to_string(),
                _ => "m".to_string(),
            };
        units.insert(name, unit);
    }
    units
}

fn with_unit(name: &str, unit: &str) -> String {
    if unit.is_empty() || unit == "-" {
        name.to_string()
    } else {
        format!("{name} ({unit})")
    }
}

/// The name of a run for legends: its folder's name.
fn run_name(out: &Path) -> String {
    out.canonicalize()
        .ok()
        .and_then(|p| p.file_name().map(|s| s.to_string_lossy().into_owned()))
        .unwrap_or_else(|| out.display().to_string())
}

/// The table `name` of each compared run; a run without it is said and left out of its charts.
fn other_tables(runs: &[&Path], name: &str) -> Vec<Option<Table>> {
    runs.iter()
        .map(|r| match Table::read(&r.join(name)) {
            Ok(t) => Some(t),
            Err(e) => {
                eprintln!("note: --compare {}: {e}; left out", r.display());
                None
            }
        })
        .collect()
}

/// The charts of the run in `out`, with the same series of each run in `compare`: one per probe,
/// then one per body and quantity.
pub fn charts(out: &Path, compare: &[PathBuf]) -> Result<Vec<Chart>, String> {
    let probes = out.join("probes.csv");
    let bodies = out.join("bodies.csv");
    if !probes.exists() && !bodies.exists() {
        return Err(format!(
            "{} holds neither probes.csv nor bodies.csv: is it the output folder of `tisphi run`?",
            out.display()
        ));
    }
    let runs: Vec<&Path> = std::iter::once(out)
        .chain(compare.iter().map(PathBuf::as_path))
        .collect();
    for r in &runs[1..] {
        if !r.is_dir() {
            return Err(format!("--compare {}: no such folder", r.display()));
        }
    }
    let names: Vec<String> = runs.iter().map(|r| run_name(r)).collect();
    let mut charts = Vec::new();
    if probes.exists() {
        let main = Table::read(&probes)?;
        let others = other_tables(&runs[1..], "probes.csv");
        charts.extend(probe_charts(&main, &others, &names, &probe_units(out)));
    }
    if bodies.exists() {
        let main = Table::read(&bodies)?;
        let others = other_tables(&runs[1..], "bodies.csv");
        charts.extend(body_charts(&main, &others, &names)?);
    }
    Ok(charts)
}

/// The table of the run followed by those of the compared runs (none where a run lacks it).
fn with_others<'a>(main: &'a Table, others: &'a [Option<Table>]) -> Vec<Option<&'a Table>> {
    std::iter::once(Some(main))
        .chain(others.iter().map(Option::as_ref))
        .collect()
}

/// A chart per column of the run's probe table `main`, with the same column of the compared
/// runs' tables `others` (the runs named `names`), its unit from `units`.
fn probe_charts(
    main: &Table,
    others: &[Option<Table>],
    names: &[String],
    units: &std::collections::BTreeMap<String, String>,
) -> Vec<Chart> {
    let mut charts = Vec::new();
    for column in main.header.iter().filter(|h| *h != "time") {
        let mut series = Vec::new();
        for (k, table) in with_others(main, others).into_iter().enumerate() {
            let Some(table) = table else { continue };
            if let (Some(t), Some(v)) = (
                table.column("time", |_| true),
                table.column(column, |_| true),
            ) {
                series.push(Series {
                    label: names[k].clone(),
                    points: t.into_iter().zip(v).collect(),
                    markers: false,
                });
            }
        }
        let unit = units.get(column).map(String::as_str).unwrap_or("");
        charts.push(Chart {
            stem: format!("probe_{column}"),
            title: column.replace('_', " "),
            y_label: with_unit(column, unit),
            series,
        });
    }
    charts
}

/// For each body of the run's body table `main`, a chart of its position, velocity, force,
/// moment and angular velocity (forces per metre of depth in 2D, where z stays 0) where it has
/// any series, with those of the compared runs' tables `others` (the runs named `names`).
fn body_charts(
    main: &Table,
    others: &[Option<Table>],
    names: &[String],
) -> Result<Vec<Chart>, String> {
    let tables = with_others(main, others);
    let c = main
        .header
        .iter()
        .position(|h| h == "body")
        .ok_or("bodies.csv: no body column")?;
    let mut body_names: Vec<String> = main.rows.iter().map(|r| r[c].clone()).collect();
    body_names.dedup();
    body_names.sort();
    body_names.dedup();
    let per_metre = main
        .column("z", |_| true)
        .is_some_and(|z| z.iter().all(|v| *v == 0.0));
    let (force, moment) = if per_metre {
        ("N/m", "N m/m")
    } else {
        ("N", "N m")
    };
    let groups: [(&str, &str, &[&str]); 5] = [
        ("position", "m", &["x", "y", "z"]),
        ("velocity", "m/s", &["vx", "vy", "vz"]),
        ("force", force, &["fx", "fy", "fz"]),
        ("moment", moment, &["mx", "my", "mz"]),
        ("angular_velocity", "rad/s", &["wx", "wy", "wz"]),
    ];
    let mut charts = Vec::new();
    for body in &body_names {
        for (group, unit, columns) in groups {
            let series = body_series(&tables, names, body, columns);
            if !series.is_empty() {
                charts.push(Chart {
                    stem: format!("body_{body}_{group}"),
                    title: format!("{body}: {}", group.replace('_', " ")),
                    y_label: with_unit(&group.replace('_', " "), unit),
                    series,
                });
            }
        }
    }
    Ok(charts)
}

/// The series of the `columns` of `body` in each of the `tables` (the run's first), labelled by the column (and the run's
/// name where runs are compared); a component that stays zero in the run (z in 2D) is left out.
fn body_series(
    tables: &[Option<&Table>],
    names: &[String],
    body: &str,
    columns: &[&str],
) -> Vec<Series> {
    let mut series = Vec::new();
    for (k, table) in tables.iter().enumerate() {
        let Some(table) = table else { continue };
        let Some(bc) = table.header.iter().position(|h| h == "body") else {
            continue;
        };
        let of_body = |r: &[String]| r[bc] == *body;
        let Some(t) = table.column("time", of_body) else {
            continue;
        };
        for col in columns {
            let Some(v) = table.column(col, of_body) else {
                continue;
            };
            if v.iter().all(|x| *x == 0.0) && k == 0 && v.len() > 1 {
                continue;
            }
            let label = if names.len() > 1 {
                format!("{col} {}", names[k])
            } else {
                col.to_string()
            };
            series.push(Series {
                label,
                points: t.iter().copied().zip(v).collect(),
                markers: false,
            });
        }
    }
    series
}

/// A reference curve `FILE[:PROBE[:TIME_SCALE:VALUE_SCALE]]`: the file's first column times
/// TIME_SCALE is the time in s, its second times VALUE_SCALE the value of PROBE (default: the
/// probe named like the second column, scales 1).
pub fn add_reference(charts: &mut [Chart], spec: &str) -> Result<(), String> {
    let mut parts = spec.split(':');
    let file = PathBuf::from(parts.next().unwrap_or_default());
    let table = Table::read(&file)?;
    if table.header.len() < 2 {
        return Err(format!(
            "{}: a reference needs two columns (time, value)",
            file.display()
        ));
    }
    let probe = parts
        .next()
        .map(str::to_string)
        .unwrap_or_else(|| table.header[1].clone());
    let scale = |s: Option<&str>, what: &str| -> Result<f64, String> {
        s.map_or(Ok(1.0), |s| {
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    format!("--reference {spec}: the {what} scale `{s}` is not a number")
                })
        })
    };
    let (ts, vs) = (scale(parts.next(), "time")?, scale(parts.next(), "value")?);
    let stem = format!("probe_{probe}");
    let available: Vec<String> = charts
        .iter()
        .filter_map(|c| c.stem.strip_prefix("probe_").map(str::to_string))
        .collect();
    let chart = charts.iter_mut().find(|c| c.stem == stem).ok_or_else(|| {
        format!(
            "--reference {spec}: the run has no probe `{probe}` (its probes: {})",
            if available.is_empty() {
                "none".into()
            } else {
                available.join(", ")
            }
        )
    })?;
    let t = table.column(&table.header[0], |_| true).unwrap_or_default();
    let v = table.column(&table.header[1], |_| true).unwrap_or_default();
    chart.series.push(Series {
        label: file
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default(),
        points: t
            .into_iter()
            .zip(v)
            .map(|(t, v)| (t * ts, v * vs))
            .collect(),
        markers: true,
    });
    Ok(())
}

/// Draws a chart to `path` (800 x 500 pixels).
pub fn draw_chart(chart: &Chart, path: &Path) -> Result<(), String> {
    register_font();
    let finite = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let all: Vec<(f64, f64)> = chart
        .series
        .iter()
        .flat_map(|s| s.points.iter().filter(finite).copied())
        .collect();
    if all.is_empty() {
        return Err(format!("{}: nothing to plot", chart.title));
    }
    let (mut t0, mut t1, mut v0, mut v1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (t, v) in &all {
        t0 = t0.min(*t);
        t1 = t1.max(*t);
        v0 = v0.min(*v);
        v1 = v1.max(*v);
    }
    if t1 <= t0 {
        t1 = t0 + 1.0;
    }
    let pad = if v1 > v0 {
        0.05 * (v1 - v0)
    } else {
        v0.abs().max(1.0) * 0.05
    };
    let (v0, v1) = (v0 - pad, v1 + pad);
    let mut rgb = vec![255u8; 800 * 500 * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (800, 500)).into_drawing_area();
        let err = |e: DrawingAreaErrorKind<_>| format!("{}: {e}", path.display());
        let mut c = ChartBuilder::on(&root)
            .caption(&chart.title, ("sans-serif", 22))
            .margin(14)
            .x_label_area_size(44)
            .y_label_area_size(80)
            .build_cartesian_2d(t0..t1, v0..v1)
            .map_err(err)?;
        c.configure_mesh()
            .x_desc("time (s)")
            .y_desc(chart.y_label.as_str())
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .light_line_style(RGBColor(246, 246, 246))
            .draw()
            .map_err(err)?;
        for (k, s) in chart.series.iter().enumerate() {
            let colour = Palette99::pick(k).to_rgba();
            let points: Vec<(f64, f64)> = s.points.iter().filter(finite).copied().collect();
            let drawn = if s.markers {
                c.draw_series(
                    points
                        .iter()
                        .map(|p| Circle::new(*p, 4, colour.stroke_width(2))),
                )
                .map_err(err)?
            } else {
                c.draw_series(LineSeries::new(points, colour.stroke_width(2)))
                    .map_err(err)?
            };
            drawn.label(s.label.as_str()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2))
            });
        }
        c.configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    crate::render::write_png(
        path,
        &crate::render::Picture {
            rgb,
            width: 800,
            height: 500,
        },
    )
}

/// `tisphi plot`: every chart of the run in `out` (with `compare` runs and `references`) to
/// PNGs in `to` (default `OUT/plots`); returns the files written.
pub fn plot(
    out: &Path,
    compare: &[PathBuf],
    references: &[String],
    to: Option<&Path>,
) -> Result<Vec<PathBuf>, String> {
    let mut charts = charts(out, compare)?;
    for r in references {
        add_reference(&mut charts, r)?;
    }
    let to = to
        .map(Path::to_path_buf)
        .unwrap_or_else(|| out.join("plots"));
    std::fs::create_dir_all(&to).map_err(|e| format!("{}: {e}", to.display()))?;
    let mut written = Vec::new();
    for chart in &charts {
        let path = to.join(format!("{}.png", chart.stem));
        let points = chart.series.iter().flat_map(|s| &s.points);
        if !points.clone().any(|(t, v)| t.is_finite() && v.is_finite()) {
            eprintln!("note: {} has no finite values; no chart", chart.title);
            continue;
        }
        draw_chart(chart, &path)?;
        written.push(path);
    }
    Ok(written)
}
