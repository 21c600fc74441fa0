//! The study's outputs: a CSV (one line per rung and backend, every
//! number), a markdown table (the same, rounded, for people and the
//! README), and a time-vs-error chart with the Pareto front marked, as
//! PNG (plotters' bitmap backend, the metrics crate's embedded font) and
//! SVG (plotters' SVG backend; text as `<text>`, so no font is embedded).
//!
//! x is a rung's wall time in seconds (tracing, sky and products), on a
//! log axis; y its relative RMSE of hourly illuminance in percent, linear
//! from 0. Circles are rungs with CPU products, triangles GPU
//! products; the front is the red line through ringed points, each
//! labelled with its rung.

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

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    study: &Study,
    title: &str,
) -> Result<(), StudyError>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(plot_err)?;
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
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 18))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d((x0 / 1.5..x1 * 1.5).log_scale(), 0.0..y1 * 1.15)
        .map_err(plot_err)?;
    chart
        .configure_mesh()
        .x_desc("wall time per run (s, 2-core machine)")
        .y_desc("relative RMSE of hourly illuminance (%)")
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(plot_err)?;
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
    for &(_, r, x, y) in &pts {
        let c = colour(&r.group);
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
    // Labels on the front's CPU rows only: a GPU row sits on its CPU twin.
    for &i in &study.front {
        if let Some(&(_, r, x, y)) = pts.iter().find(|p| p.0 == i && p.1.products == "cpu") {
            chart
                .draw_series(std::iter::once(Text::new(
                    format!(" {}", r.rung),
                    (x, y),
                    ("sans-serif", 12).into_font().color(&BLACK),
                )))
                .map_err(plot_err)?;
        }
    }
    // Legend: groups by colour, backends by marker.
    let mut ly = 40;
    for g in groups
        .into_iter()
        .filter(|g| study.rows.iter().any(|r| r.group == *g))
    {
        root.draw(&Circle::new((w_of(root) - 150, ly), 5, colour(g).filled()))
            .map_err(plot_err)?;
        root.draw(&Text::new(
            g.to_string(),
            (w_of(root) - 140, ly - 7),
            ("sans-serif", 13).into_font().color(&BLACK),
        ))
        .map_err(plot_err)?;
        ly += 18;
    }
    root.draw(&Text::new(
        "o CPU products, ^ GPU products, red: Pareto front".to_string(),
        (w_of(root) - 430, h_of(root) - 75),
        ("sans-serif", 12).into_font().color(&BLACK),
    ))
    .map_err(plot_err)?;
    root.present().map_err(plot_err)?;
    Ok(())
}

fn w_of<DB: DrawingBackend>(a: &DrawingArea<DB, Shift>) -> i32 {
    a.dim_in_pixel().0 as i32
}

fn h_of<DB: DrawingBackend>(a: &DrawingArea<DB, Shift>) -> i32 {
    a.dim_in_pixel().1 as i32
}
