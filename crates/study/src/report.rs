//! The study's outputs: a CSV (one line per rung and backend, every
//! number), a markdown table (the same, rounded, for people and the
//! README), and a time-vs-error chart with the Pareto front marked, as
//! PNG (plotters' bitmap backend, the metrics crate's embedded font) and
//! SVG (plotters' SVG backend; text as `<text>`, so no font is embedded).
//!
//! x is a rung's wall time in seconds (tracing, sky and products), on a
//! log axis; y its relative RMSE of hourly illuminance in percent, linear
//! from 0, ticks at 1, 2 and 5 times the powers of ten (every multiple
//! where the range is narrow). Circles are rungs with CPU products,
//! triangles GPU products; the front is the red line through ringed
//! points, each labelled with its rung where the label covers no point
//! and no other label. The legend has its own column right of the chart.

use std::fmt::Write as _;
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::{Row, Study, StudyError};

fn opt(v: Option<f64>, scale: f64, digits: usize) -> String {
    v.map_or("n/a".into(), |x| format!("{:.*}", digits, x * scale))
}

/// The CSV text: a header line, then one line per row.
pub fn csv(study: &Study) -> String {
    let mut s = String::from(
        "rung,group,bounces,samples,mf,view_resolution,sun_bsdf,tracer,products,trace_s,sky_s,product_s,total_s,paths,\
         rmse_rel_pct,max_annual_rel_pct,da_err_pp,da_max_err_pp,sda_err_pp,ase_err_pp,dgp_rmse,dgp_max,pareto,note\n",
    );
    for (i, r) in study.rows.iter().enumerate() {
        let e = &r.errors;
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{:.3},{:.3},{:.3},{:.3},{},{:.4},{:.4},{:.3},{:.3},{:.3},{},{},{},{},{}",
            r.rung,
            r.group,
            r.settings.bounces,
            r.settings.samples,
            r.settings.sky_subdivision,
            r.settings
                .view_resolution
                .map_or(String::new(), |[x, y]| format!("{x}x{y}")),
            if r.settings.sun_klems { "klems" } else { "exact" },
            r.tracer,
            r.products,
            r.trace_s,
            r.sky_s,
            r.product_s,
            r.total_s,
            r.paths,
            100.0 * e.rmse_rel,
            100.0 * e.max_annual_rel,
            e.da_pp,
            e.da_max_pp,
            e.sda_pp,
            opt(e.ase_pp, 1.0, 3),
            opt(e.dgp_rmse, 1.0, 5),
            opt(e.dgp_max, 1.0, 5),
            u8::from(study.front.contains(&i)),
            r.note.replace(',', ";"),
        );
    }
    s
}

/// The markdown table, with a line on what the columns mean.
pub fn markdown(study: &Study) -> String {
    let mut s = String::from(
        "| rung | -ab | -ad | MF | view | tracer | products | trace s | sky s | products s | total s | paths | rel RMSE % | max annual % | DA pp | DA max pp | sDA pp | ASE pp | DGP RMSE | DGP max | front |\n\
         |---|---:|---:|---:|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|:-:|\n",
    );
    for (i, r) in study.rows.iter().enumerate() {
        let e = &r.errors;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {:.1} | {:.1} | {:.1} | {:.1} | {:.2e} | {:.2} | {:.2} | {:.2} | {:.1} | {:.1} | {} | {} | {} | {} |",
            r.rung,
            r.settings.bounces,
            r.settings.samples,
            r.settings.sky_subdivision,
            r.settings
                .view_resolution
                .map_or("-".into(), |[x, y]| format!("{x}x{y}")),
            r.tracer,
            r.products,
            r.trace_s,
            r.sky_s,
            r.product_s,
            r.total_s,
            r.paths as f64,
            100.0 * e.rmse_rel,
            100.0 * e.max_annual_rel,
            e.da_pp,
            e.da_max_pp,
            e.sda_pp,
            opt(e.ase_pp, 1.0, 2),
            opt(e.dgp_rmse, 1.0, 4),
            opt(e.dgp_max, 1.0, 4),
            if study.front.contains(&i) { "*" } else { "" },
        );
    }
    s
}

/// Chart size in pixels.
pub const PLOT_SIZE: (u32, u32) = (900, 600);

/// Writes the chart as PNG to `png` and as SVG to `svg`.
pub fn plot(study: &Study, title: &str, png: &Path, svg: &Path) -> Result<(), StudyError> {
    daylight_metrics::plot::register_font();
    let (w, h) = PLOT_SIZE;
    let mut buf = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        draw(&root, study, title)?;
    }
    let img = image::RgbImage::from_raw(w, h, buf).expect("the buffer is w x h x 3");
    img.save_with_format(png, image::ImageFormat::Png)
        .map_err(|e| StudyError::Plot(format!("{}: {e}", png.display())))?;
    let root = SVGBackend::new(svg, (w, h)).into_drawing_area();
    draw(&root, study, title)?;
    Ok(())
}

fn plot_err<E: std::fmt::Debug>(e: E) -> StudyError {
    StudyError::Plot(format!("{e:?}"))
}

/// The points drawn: rows with a finite positive time and error (the
/// reference's zero error has no place on a log axis).
fn drawn(study: &Study) -> Vec<(usize, &Row, f64, f64)> {
    study
        .rows
        .iter()
        .enumerate()
        .filter(|(_, r)| r.total_s > 0.0 && r.errors.rmse_rel > 0.0 && r.total_s.is_finite())
        .map(|(i, r)| (i, r, r.total_s, 100.0 * r.errors.rmse_rel))
        .collect()
}

/// The ticks of a log axis from `lo` to `hi`: 1, 2 and 5 times the powers
/// of ten inside it, or every integer multiple of the decade where that
/// gives fewer than three (a range narrower than a factor of 5).
fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    if !(lo > 0.0 && hi > lo && hi.is_finite()) {
        return Vec::new();
    }
    let within = |mult: &[f64]| -> Vec<f64> {
        let mut out = Vec::new();
        let mut decade = 10f64.powi(lo.log10().floor() as i32);
        while decade <= hi {
            for &m in mult {
                let v = m * decade;
                if v >= lo * (1.0 - 1e-9) && v <= hi * (1.0 + 1e-9) {
                    out.push(v);
                }
            }
            decade *= 10.0;
        }
        out
    };
    let t = within(&[1.0, 2.0, 5.0]);
    if t.len() >= 3 {
        t
    } else {
        within(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0])
    }
}

/// A tick's text: as few digits as the value needs (0.2, 5, 100).
fn tick_text(v: f64) -> String {
    let t = format!("{v:.3}");
    let t = t.trim_end_matches('0').trim_end_matches('.');
    t.to_string()
}

/// An axis-aligned box in pixels: x, y of its top-left corner, width, height.
type PixelBox = (i32, i32, i32, i32);

fn overlaps(a: PixelBox, b: PixelBox) -> bool {
    a.0 < b.0 + b.2 && b.0 < a.0 + a.2 && a.1 < b.1 + b.3 && b.1 < a.1 + a.3
}

/// The width in pixels of `text` in the 12- and 13-pixel sans-serif of the
/// chart (7 pixels a character: wide enough for digits and capitals).
fn text_width(text: &str) -> i32 {
    7 * text.chars().count() as i32
}

/// Where a point's label goes: the first of eight places around the
/// point (right, left, above, below and the diagonals) whose box covers
/// no point and no label already placed and stays inside `area`; `None`
/// where every place is taken.
fn place_label(
    (x, y): (i32, i32),
    width: i32,
    taken: &[PixelBox],
    area: PixelBox,
) -> Option<PixelBox> {
    let h = 14;
    let gap = 9;
    let places = [
        (x + gap, y - h / 2),
        (x - gap - width, y - h / 2),
        (x - width / 2, y - gap - h),
        (x - width / 2, y + gap),
        (x + gap, y - gap - h),
        (x + gap, y + gap),
        (x - gap - width, y - gap - h),
        (x - gap - width, y + gap),
    ];
    places
        .into_iter()
        .map(|(bx, by)| (bx, by, width, h))
        .find(|b| {
            b.0 >= area.0
                && b.1 >= area.1
                && b.0 + b.2 <= area.0 + area.2
                && b.1 + b.3 <= area.1 + area.3
                && !taken.iter().any(|t| overlaps(*b, *t))
        })
}

/// Width in pixels of the legend column, right of the chart.
const LEGEND_WIDTH: u32 = 190;

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    study: &Study,
    title: &str,
) -> Result<(), StudyError>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(plot_err)?;
    // The legend has a column of its own, outside the data.
    let (left, legend) = root.split_horizontally(w_of(root) - LEGEND_WIDTH as i32);
    let pts = drawn(study);
    let (mut x0, mut x1, mut y1) = (f64::MAX, f64::MIN, f64::MIN);
    for &(_, _, x, y) in &pts {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y1 = y1.max(y);
    }
    if pts.is_empty() {
        (x0, x1, y1) = (0.1, 10.0, 10.0);
    }
    let (lo, hi) = (x0 / 1.5, x1 * 1.5);
    let mut chart = ChartBuilder::on(&left)
        .caption(title, ("sans-serif", 18))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d((lo..hi).log_scale(), 0.0..y1 * 1.15)
        .map_err(plot_err)?;
    // The x ticks are drawn below (plotters' log ticks crowd a narrow
    // range: "70.080.090.0100.0"); the mesh keeps the y axis's.
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .x_label_formatter(&|_| String::new())
        .x_desc("wall time per run (s, 2-core machine, log scale)")
        .y_desc("relative RMSE of hourly illuminance (%)")
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(plot_err)?;
    let grey = RGBColor(225, 225, 225);
    let mut tick_boxes: Vec<PixelBox> = Vec::new();
    for v in log_ticks(lo, hi) {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(v, 0.0), (v, y1 * 1.15)],
                grey.stroke_width(1),
            )))
            .map_err(plot_err)?;
        let (px, py) = chart.backend_coord(&(v, 0.0));
        let text = tick_text(v);
        let w = text_width(&text);
        let b = (px - w / 2, py + 6, w, 14);
        // A tick whose text would touch the previous one is left bare.
        if tick_boxes
            .last()
            .is_some_and(|t| overlaps((b.0 - 4, b.1, b.2 + 8, b.3), *t))
        {
            continue;
        }
        tick_boxes.push(b);
        left.draw(&PathElement::new(vec![(px, py), (px, py + 4)], BLACK))
            .map_err(plot_err)?;
        left.draw(&Text::new(
            text,
            (b.0, b.1),
            ("sans-serif", 13).into_font().color(&BLACK),
        ))
        .map_err(plot_err)?;
    }
    let groups = [
        "preset", "bounces", "samples", "sky", "view", "base", "bsdf",
    ];
    let colour = |g: &str| -> RGBColor {
        match groups.iter().position(|x| *x == g) {
            Some(0) => RGBColor(0, 0, 0),
            Some(1) => RGBColor(31, 119, 180),
            Some(2) => RGBColor(44, 160, 44),
            Some(3) => RGBColor(148, 103, 189),
            Some(4) => RGBColor(255, 127, 14),
            Some(5) => RGBColor(127, 127, 127),
            Some(6) => RGBColor(214, 39, 40),
            _ => RGBColor(127, 127, 127),
        }
    };
    // The front first, under the points.
    let front: Vec<(f64, f64)> = study
        .front
        .iter()
        .filter_map(|&i| pts.iter().find(|p| p.0 == i).map(|p| (p.2, p.3)))
        .collect();
    chart
        .draw_series(std::iter::once(PathElement::new(
            front.clone(),
            RED.stroke_width(2),
        )))
        .map_err(plot_err)?;
    chart
        .draw_series(
            front
                .iter()
                .map(|&p| Circle::new(p, 9, RED.stroke_width(2))),
        )
        .map_err(plot_err)?;
    // Every point's box (its ring's), so that no label covers a point.
    let mut taken: Vec<PixelBox> = Vec::new();
    for &(_, r, x, y) in &pts {
        let c = colour(&r.group);
        let (px, py) = chart.backend_coord(&(x, y));
        taken.push((px - 9, py - 9, 19, 19));
        if r.products == "gpu" {
            chart
                .draw_series(std::iter::once(TriangleMarker::new((x, y), 6, c.filled())))
                .map_err(plot_err)?;
        } else {
            chart
                .draw_series(std::iter::once(Circle::new((x, y), 5, c.filled())))
                .map_err(plot_err)?;
        }
    }
    // Labels on the front's CPU rows only (a GPU row sits on its CPU
    // twin), each where it covers no point and no other label; a label
    // with no free place is left out (the table names every rung).
    let (ax, ay) = chart.plotting_area().get_base_pixel();
    let (aw, ah) = chart.plotting_area().dim_in_pixel();
    let area = (ax, ay, aw as i32, ah as i32);
    for &i in &study.front {
        if let Some(&(_, r, x, y)) = pts.iter().find(|p| p.0 == i && p.1.products == "cpu") {
            let p = chart.backend_coord(&(x, y));
            let text = r.rung.clone();
            if let Some(b) = place_label(p, text_width(&text), &taken, area) {
                taken.push(b);
                left.draw(&Text::new(
                    text,
                    (b.0, b.1),
                    ("sans-serif", 12).into_font().color(&BLACK),
                ))
                .map_err(plot_err)?;
            }
        }
    }
    // Legend: groups by colour (swatches), backends by marker, in its
    // own column.
    let mut ly = 60;
    for g in groups
        .into_iter()
        .filter(|g| study.rows.iter().any(|r| r.group == *g))
    {
        legend
            .draw(&Rectangle::new(
                [(10, ly - 5), (20, ly + 5)],
                colour(g).filled(),
            ))
            .map_err(plot_err)?;
        legend
            .draw(&Text::new(
                g.to_string(),
                (28, ly - 7),
                ("sans-serif", 13).into_font().color(&BLACK),
            ))
            .map_err(plot_err)?;
        ly += 20;
    }
    ly += 10;
    for line in ["o CPU products", "^ GPU products", "red: Pareto front"] {
        legend
            .draw(&Text::new(
                line.to_string(),
                (10, ly),
                ("sans-serif", 12).into_font().color(&BLACK),
            ))
            .map_err(plot_err)?;
        ly += 18;
    }
    root.present().map_err(plot_err)?;
    Ok(())
}

fn w_of<DB: DrawingBackend>(a: &DrawingArea<DB, Shift>) -> i32 {
    a.dim_in_pixel().0 as i32
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Errors, Row, Settings, Study};

    fn row(rung: &str, group: &str, products: &str, t: f64, err: f64) -> Row {
        Row {
            rung: rung.into(),
            group: group.into(),
            settings: Settings {
                bounces: 4,
                samples: 1024,
                sky_subdivision: 1,
                view_resolution: None,
                sun_klems: false,
            },
            tracer: "cpu".into(),
            products: products.into(),
            trace_s: t,
            sky_s: 0.0,
            product_s: 0.0,
            total_s: t,
            paths: 0,
            errors: Errors {
                rmse_rel: err,
                ..Errors::default()
            },
            note: String::new(),
        }
    }

    /// The `<text>` elements of an SVG: x, y and the text.
    fn texts(svg: &str) -> Vec<(f64, f64, String)> {
        let attr = |tag: &str, name: &str| -> f64 {
            let k = format!(" {name}=\"");
            let i = tag.find(&k).expect(name) + k.len();
            tag[i..i + tag[i..].find('"').unwrap()].parse().unwrap()
        };
        svg.split("<text")
            .skip(1)
            .map(|t| {
                let tag = &t[..t.find('>').unwrap()];
                let body = &t[t.find('>').unwrap() + 1..t.find("</text>").unwrap()];
                (attr(tag, "x"), attr(tag, "y"), body.trim().to_string())
            })
            .collect()
    }

    /// The centres of the SVG's circles.
    fn circles(svg: &str) -> Vec<(f64, f64)> {
        let attr = |tag: &str, name: &str| -> f64 {
            let k = format!(" {name}=\"");
            let i = tag.find(&k).expect(name) + k.len();
            tag[i..i + tag[i..].find('"').unwrap()].parse().unwrap()
        };
        svg.split("<circle")
            .skip(1)
            .map(|t| {
                let tag = &t[..t.find('>').unwrap()];
                (attr(tag, "cx"), attr(tag, "cy"))
            })
            .collect()
    }

    #[test]
    fn log_ticks_are_one_two_five_or_every_multiple_in_a_narrow_range() {
        assert_eq!(
            log_ticks(0.3, 120.0),
            vec![0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0]
        );
        assert_eq!(
            log_ticks(46.0, 150.0),
            vec![50.0, 60.0, 70.0, 80.0, 90.0, 100.0]
        );
        assert!(log_ticks(0.0, 1.0).is_empty());
        assert_eq!(tick_text(0.5), "0.5");
        assert_eq!(tick_text(100.0), "100");
    }

    /// A study whose rungs crowd a narrow range of times (70 to 100 s,
    /// where plotters' own ticks ran together as "70.080.090.0100.0"), with
    /// a front of close points: the tick texts do not touch, the legend
    /// lies right of every data point, and no rung label covers a point
    /// or another label.
    #[test]
    fn the_chart_is_readable_ticks_apart_legend_outside_labels_off_the_points() {
        let mut rows = vec![row("reference", "preset", "cpu", 0.0, 0.0)];
        for (i, (t, e)) in [
            (70.0, 0.09),
            (72.0, 0.085),
            (75.0, 0.07),
            (80.0, 0.06),
            (81.0, 0.058),
            (90.0, 0.05),
            (100.0, 0.04),
        ]
        .into_iter()
        .enumerate()
        {
            let g = ["bounces", "samples"][i % 2];
            rows.push(row(&format!("{g}-{i}"), g, "cpu", t, e));
            rows.push(row(&format!("{g}-{i}"), g, "gpu", t * 0.98, e));
        }
        let study = Study {
            config: "test".into(),
            front: (1..rows.len()).step_by(2).collect(),
            rows,
            skipped: Vec::new(),
            notes: Vec::new(),
            seconds: 1.0,
        };
        daylight_metrics::plot::register_font();
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, PLOT_SIZE).into_drawing_area();
            draw(&root, &study, "crowded").unwrap();
        }
        let t = texts(&svg);
        let points = circles(&svg);
        let data_right = points.iter().map(|p| p.0).fold(0.0, f64::max);
        // Ticks: the numeric texts in the row below the plot.
        let tick_y = t
            .iter()
            .filter(|x| x.2 == "100")
            .map(|x| x.1)
            .next()
            .expect("a tick at 100 s");
        let mut ticks: Vec<&(f64, f64, String)> = t
            .iter()
            .filter(|x| x.1 == tick_y && x.2.parse::<f64>().is_ok())
            .collect();
        ticks.sort_by(|a, b| a.0.total_cmp(&b.0));
        assert!(ticks.len() >= 3, "{ticks:?}");
        for w in ticks.windows(2) {
            let end = w[0].0 + 7.0 * w[0].2.len() as f64;
            assert!(end < w[1].0, "ticks {:?} and {:?} touch", w[0], w[1]);
        }
        // The legend's texts start right of every data point.
        for name in ["bounces", "samples", "o CPU products"] {
            let l = t.iter().find(|x| x.2 == name).expect(name);
            assert!(
                l.0 > data_right + 10.0,
                "legend {name} at {} inside the data (right edge {data_right})",
                l.0
            );
        }
        // Labels: a box of 7 px a character, 14 high, from (x, y).
        let labels: Vec<&(f64, f64, String)> = t
            .iter()
            .filter(|x| x.2.starts_with("bounces-") || x.2.starts_with("samples-"))
            .collect();
        assert!(
            labels.len() >= 4,
            "most of the front is labelled: {labels:?}"
        );
        let boxes: Vec<(f64, f64, f64, f64)> = labels
            .iter()
            .map(|l| (l.0, l.1, 7.0 * l.2.len() as f64, 14.0))
            .collect();
        for (i, a) in boxes.iter().enumerate() {
            for p in &points {
                let inside = p.0 > a.0 - 5.0
                    && p.0 < a.0 + a.2 + 5.0
                    && p.1 > a.1 - 5.0
                    && p.1 < a.1 + a.3 + 5.0;
                assert!(!inside, "label {:?} covers the point {p:?}", labels[i]);
            }
            for (j, b) in boxes.iter().enumerate().skip(i + 1) {
                let meet = a.0 < b.0 + b.2 && b.0 < a.0 + a.2 && a.1 < b.1 + b.3 && b.1 < a.1 + a.3;
                assert!(!meet, "labels {:?} and {:?} overlap", labels[i], labels[j]);
            }
        }
    }
}
