//! `report.html` of a run with `[metrics]`: what was computed and how
//! (occupancy, thresholds, the blinds), one table of every grid's
//! metrics, LEED Option 1 and EN 17037 where asked, and pictures in
//! `report/`: plan-view false-colour maps of each grid's DA, UDI and mean
//! illuminance, a temporal map of one sensor's illuminance, and with
//! LM-83 blinds each window group's state and each grid's sunlit share
//! hour by hour. Plain HTML with relative links, nothing fetched.

// The pictures' closures return the metrics crate's error, which carries
// its file and cause by value (large by design; errors are rare).
#![allow(clippy::result_large_err)]

use std::fmt::Write as _;

use daylight_metrics::compliance::Leed;
use daylight_metrics::plot::{grid_map, temporal_map, ColorScale};

use super::metrics::{GridResult, MetricsPlan, States};
use super::plan::Plan;
use super::ProjectError;

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn pct(v: f64) -> String {
    format!("{:.1}%", 100.0 * v)
}

/// Writes `report.html` and its pictures; returns the files written.
pub(super) fn write(
    plan: &Plan,
    m: &MetricsPlan,
    states: &States,
    results: &[GridResult],
    leed: Option<&Leed>,
    out: &mut super::publish::Results,
) -> Result<Vec<String>, ProjectError> {
    let mut written = Vec::new();
    let mut pictures: Vec<(String, String)> = Vec::new();
    let mut picture = |out: &mut super::publish::Results,
                       name: String,
                       caption: String,
                       draw: &dyn Fn(&std::path::Path) -> daylight_metrics::Result<()>|
     -> Result<(), ProjectError> {
        let rel = format!("report/{name}");
        let path = out.staged(&rel);
        draw(&path).map_err(|e| ProjectError::Config {
            path: path.clone(),
            message: e.to_string(),
        })?;
        written.push(out.published(&rel).display().to_string());
        pictures.push((rel, caption));
        Ok(())
    };
    let year = plan.weather.records.len() == 8760;
    let pct_scale = ColorScale::linear(0.0, 100.0);
    for r in results {
        let xy: Vec<(f64, f64)> = plan.grids[r.grid]
            .senders
            .iter()
            .map(|s| match s {
                daylight_trace::Sender::Sensor { origin, .. } => (origin[0], origin[1]),
                _ => (0.0, 0.0),
            })
            .collect();
        let g = &r.metrics;
        let da: Vec<f64> = g.sensors.iter().map(|s| 100.0 * s.da).collect();
        let udi: Vec<f64> = g.sensors.iter().map(|s| 100.0 * s.udi_within).collect();
        let t = &m.thresholds;
        picture(
            out,
            format!("{}_da.png", r.name),
            format!(
                "{}: DA {} lux per sensor (sDA {})",
                r.name,
                t.da,
                pct(g.sda)
            ),
            &|p| {
                grid_map(
                    p,
                    &xy,
                    &da,
                    &pct_scale,
                    &format!("{}: DA {} lux", r.name, t.da),
                    "DA %",
                )
                .map(|_| ())
            },
        )?;
        picture(
            out,
            format!("{}_udi.png", r.name),
            format!(
                "{}: UDI {}-{} lux per sensor",
                r.name, t.udi_low, t.udi_high
            ),
            &|p| {
                grid_map(
                    p,
                    &xy,
                    &udi,
                    &pct_scale,
                    &format!("{}: UDI {}-{} lux", r.name, t.udi_low, t.udi_high),
                    "UDI %",
                )
                .map(|_| ())
            },
        )?;
        let top = r.mean_lux.iter().copied().fold(1.0, f64::max);
        picture(
            out,
            format!("{}_mean_lux.png", r.name),
            format!("{}: mean illuminance over the occupied hours", r.name),
            &|p| {
                grid_map(
                    p,
                    &xy,
                    &r.mean_lux,
                    &ColorScale::linear(0.0, top),
                    &format!("{}: mean occupied lux", r.name),
                    "lux",
                )
                .map(|_| ())
            },
        )?;
        if let (true, Some(t)) = (year, &r.temporal) {
            let n = m.temporal_sensor;
            let s: Vec<f64> = t.iter().map(|&v| v as f64).collect();
            picture(
                out,
                format!("{}_sensor{n}_temporal.png", r.name),
                format!("{}: sensor {n}, illuminance every hour of the year", r.name),
                &|p| {
                    temporal_map(
                        p,
                        &s,
                        &ColorScale::linear(0.0, 3000.0),
                        &format!("{}: sensor {n} illuminance", r.name),
                        "lux",
                    )
                    .map(|_| ())
                },
            )?;
            if let Some(b) = &states.operated[r.grid] {
                let share: Vec<f64> = b.share_operated.iter().map(|v| 100.0 * v).collect();
                picture(
                    out,
                    format!("{}_sunlit_share.png", r.name),
                    format!(
                        "{}: area share at 1000 lux or more of direct sun, blinds as operated ({} failing hours)",
                        r.name,
                        b.failing.len()
                    ),
                    &|p| {
                        temporal_map(
                            p,
                            &share,
                            &ColorScale::linear(0.0, 10.0),
                            &format!("{}: sunlit share, operated", r.name),
                            "%",
                        )
                        .map(|_| ())
                    },
                )?;
            }
        }
    }
    if year && m.blinds {
        for (wi, w) in plan.windows.iter().enumerate() {
            if w.states.len() < 2 {
                continue;
            }
            let s: Vec<f64> = states.schedule[wi].iter().map(|&x| x as f64).collect();
            let name = w.window.name();
            picture(
                out,
                format!("blinds_{name}.png"),
                format!(
                    "window group {name}: {} (0) or {} (1), every hour",
                    w.states[0].name, w.states[1].name
                ),
                &|p| {
                    temporal_map(
                        p,
                        &s,
                        &ColorScale::linear(0.0, 1.0),
                        &format!("{name}: blinds state"),
                        "state",
                    )
                    .map(|_| ())
                },
            )?;
        }
    }

    let mut h = String::new();
    let title = format!("daylight report: {}", plan.config_path.display());
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{t}</title>\n\
         <style>body{{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}}\
         table{{border-collapse:collapse;margin:1em 0}}td,th{{border:1px solid #bbb;padding:3px 8px;text-align:right}}\
         figure{{display:inline-block;margin:1em;vertical-align:top}}img{{max-width:100%;border:1px solid #ddd}}</style></head>\n\
         <body><h1>{t}</h1>\n<p>{method}; weather {w} ({n} time steps).</p>\n<ul>\n",
        t = escape(&title),
        method = escape(&plan.method.reason),
        w = escape(&plan.weather_path.display().to_string()),
        n = plan.weather.records.len(),
    );
    let t = &m.thresholds;
    let mut notes = m.notes.clone();
    notes.push(format!(
        "DA and sDA at {} lux (sDA: DA at least {}% of the occupied hours), UDI {}-{} lux, ASE: {} lux or more of direct sun for more than {} occupied hours",
        t.da,
        100.0 * t.sda_fraction,
        t.udi_low,
        t.udi_high,
        t.ase_lux,
        t.ase_hours
    ));
    notes.push(if m.blinds {
        "blinds: operated per IES LM-83 (a group closes when more than 2% of the grid's area gets 1000 lux or more of direct sun, the largest contributor first); ASE with every group open".to_string()
    } else {
        "blinds: as each window group's schedule gives (ASE from the direct sun of those states)".to_string()
    });
    for n in &notes {
        let _ = writeln!(h, "<li>{}</li>", escape(n));
    }
    h.push_str("</ul>\n<h2>Grids</h2>\n<table>\n<tr><th>grid</th><th>sensors</th><th>area m2</th><th>occupied h</th><th>DA</th><th>cDA</th><th>UDI&lt;</th><th>UDI</th><th>UDI&gt;</th><th>sDA</th><th>ASE</th><th>failing h</th><th>EN 17037</th></tr>\n");
    for r in results {
        let g = &r.metrics;
        // No cell areas: every sensor weighs the same, no area is known.
        let area = r
            .areas
            .as_ref()
            .map_or("-".to_string(), |a| format!("{:.2}", a.iter().sum::<f64>()));
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{area}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(&r.name),
            r.sensors,
            g.occupied_hours,
            pct(g.da),
            pct(g.cda),
            pct(g.udi_below),
            pct(g.udi_within),
            pct(g.udi_above),
            pct(g.sda),
            g.ase.map_or("-".into(), pct),
            r.failing.len(),
            r.en17037
                .as_ref()
                .map_or("-".to_string(), |e| e.level.unwrap_or("none").to_string()),
        );
    }
    h.push_str("</table>\n");
    if let Some(l) = leed {
        let _ = write!(
            h,
            "<h2>LEED v4.1 Daylight Option 1</h2>\n<table>\n<tr><th>sDA (all grids)</th><th>ASE (all grids)</th><th>every space 55%</th><th>points</th></tr>\n\
             <tr><td>{}</td><td>{}</td><td>{}</td><td>{}{}</td></tr>\n</table>\n",
            pct(l.sda),
            l.ase.map_or("-".into(), pct),
            if l.every_space_55 { "yes" } else { "no" },
            l.points,
            if l.exemplary { " (exemplary performance)" } else { "" },
        );
        if !l.failing_grids.is_empty() {
            let _ = writeln!(
                h,
                "<p>No point: in {} some occupied hour has more than 2% of the area sunlit with every group closed (metrics/failing_hours.csv).</p>",
                escape(&l.failing_grids.join(", "))
            );
        }
        if !l.ase_over_10.is_empty() {
            let _ = writeln!(
                h,
                "<p>ASE above 10% in {}: say in writing how glare is addressed.</p>",
                escape(&l.ase_over_10.join(", "))
            );
        }
    }
    let en: Vec<&GridResult> = results.iter().filter(|r| r.en17037.is_some()).collect();
    if !en.is_empty() {
        h.push_str("<h2>EN 17037 daylight provision</h2>\n<table>\n<tr><th>grid</th><th>level</th><th>target lux</th><th>area at target</th><th>minimum lux</th><th>area at minimum</th><th>met</th></tr>\n");
        for r in en {
            let e = r.en17037.as_ref().expect("filtered");
            for l in &e.levels {
                let _ = writeln!(
                    h,
                    "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                    escape(&r.name),
                    l.level,
                    l.target_lux,
                    pct(l.target_share),
                    l.minimum_lux,
                    pct(l.minimum_share),
                    if l.target_passes && l.minimum_passes { "yes" } else { "no" }
                );
            }
        }
        h.push_str("</table>\n");
    }
    h.push_str("<h2>Pictures</h2>\n");
    for (rel, caption) in &pictures {
        let _ = writeln!(
            h,
            "<figure><a href=\"{r}\"><img src=\"{r}\" alt=\"{c}\"></a><figcaption>{c}</figcaption></figure>",
            r = escape(rel),
            c = escape(caption)
        );
    }
    h.push_str("</body></html>\n");
    super::run::write_atomic(&out.staged("report.html"), h.as_bytes())?;
    written.push(out.published("report.html").display().to_string());
    Ok(written)
}
