//! `converge.svg`: relMSE against seconds, log–log, one curve per
//! integrator × backend (× photon ladder), the reference's noise floor
//! dashed, axes labelled with units and the devices (plotters, SVG).

use plotters::prelude::*;

use super::Run;

const COLOURS: [RGBColor; 6] = [RGBColor(31, 119, 180), RGBColor(214, 39, 40), RGBColor(44, 160, 44), RGBColor(255, 127, 14), RGBColor(148, 103, 189), RGBColor(23, 190, 207)];

/// Writes the plot of `runs` to `path`. `floor`: the reference's own
/// relMSE, `title`: the scene and the reference's label, `devices`: what
/// each backend ran on.
pub fn write_svg(path: &std::path::Path, runs: &[Run], floor: f64, title: &str, devices: &str) -> Result<(), String> {
    let pts = |r: &Run| (r.times.total.max(1e-3), r.metrics.rel_mse);
    let positive: Vec<(f64, f64)> = runs.iter().map(pts).filter(|p| p.1 > 0.0).collect();
    if positive.is_empty() {
        return Err("no run has a positive error to plot".into());
    }
    let (mut t0, mut t1) = (f64::MAX, f64::MIN);
    let (mut e0, mut e1) = (f64::MAX, f64::MIN);
    for &(t, e) in &positive {
        t0 = t0.min(t);
        t1 = t1.max(t);
        e0 = e0.min(e);
        e1 = e1.max(e);
    }
    if floor > 0.0 {
        e0 = e0.min(floor);
    }
    let (t0, t1) = (t0 / 1.5, t1 * 1.5);
    let (e0, e1) = (e0 / 2.0, e1 * 2.0);
    let root = SVGBackend::new(path, (900, 620)).into_drawing_area();
    let err = |e: DrawingAreaErrorKind<_>| format!("cannot draw `{}`: {e:?}", path.display());
    root.fill(&WHITE).map_err(err)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(72)
        .build_cartesian_2d((t0..t1).log_scale(), (e0..e1).log_scale())
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_labels(6)
        .y_labels(8)
        .light_line_style(RGBColor(238, 238, 238))
        .x_desc(format!("wall time, seconds ({devices})"))
        .y_desc("relMSE against the reference (its noise removed)")
        .x_label_formatter(&|v| format!("{v:.3}").trim_end_matches('0').trim_end_matches('.').to_string())
        .y_label_formatter(&|v| format!("{v:.1e}"))
        .draw()
        .map_err(err)?;
    let curves = super::curves(runs);
    for (k, curve) in curves.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        let line: Vec<(f64, f64)> = runs.iter().filter(|r| &r.curve() == curve).map(pts).filter(|p| p.1 > 0.0).collect();
        chart
            .draw_series(LineSeries::new(line.clone(), colour.stroke_width(2)))
            .map_err(err)?
            .label(curve.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
        chart.draw_series(line.iter().map(|&p| Circle::new(p, 3, colour.filled()))).map_err(err)?;
    }
    if floor > 0.0 {
        // Dashes: short segments along the floor, evenly spaced in log t.
        let n = 40;
        let at = |i: i32| t0 * (t1 / t0).powf(i as f64 / n as f64);
        let grey = RGBColor(110, 110, 110);
        chart
            .draw_series((0..n).step_by(2).map(|i| PathElement::new(vec![(at(i), floor), (at(i + 1), floor)], grey.stroke_width(1))))
            .map_err(err)?
            .label("reference noise floor")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 8, y), (x + 12, y), (x + 20, y)], grey.stroke_width(1)));
    }
    chart.configure_series_labels().background_style(WHITE.mix(0.85)).border_style(BLACK).position(SeriesLabelPosition::UpperRight).draw().map_err(err)?;
    root.present().map_err(err)?;
    Ok(())
}
