//! Line plots as SVG strings (plotters, SVG backend): series with optional p05–p95 bands,
//! dashed horizontal limits and vertical markers.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Colour-blind-friendly categorical palette (Okabe–Ito, then tab10 tones).
const PALETTE: [RGBColor; 10] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
    RGBColor(230, 159, 0),
    RGBColor(0, 0, 0),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(127, 127, 127),
];

/// One plotted line with an optional band.
pub struct Series {
    pub name: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub lo: Option<Vec<f64>>,
    pub hi: Option<Vec<f64>>,
}

/// Draw a line plot as an SVG string.
pub fn plot_svg(
    title: &str,
    xlabel: &str,
    ylabel: &str,
    series: &[Series],
    limits: &[(f64, String)],
    vlines: &[(f64, String)],
) -> anyhow::Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (860, 500)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| anyhow::anyhow!("{e}"))?;
        let xs = series.iter().flat_map(|s| s.x.iter().copied());
        let (mut x0, mut x1) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
        if !x0.is_finite() {
            (x0, x1) = (0.0, 1.0);
        }
        if x1 <= x0 {
            x1 = x0 + 1.0;
        }
        let ys = series.iter().flat_map(|s| {
            s.y.iter()
                .chain(s.lo.iter().flatten())
                .chain(s.hi.iter().flatten())
                .copied()
                .filter(|v| v.is_finite())
        });
        let (mut y0, mut y1) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
            (a.min(y), b.max(y))
        });
        if !y0.is_finite() {
            (y0, y1) = (0.0, 1.0);
        }
        // show the first limit always, further ones when the data come within 60 % of them
        for (i, (v, _)) in limits.iter().enumerate() {
            if i == 0 || *v <= y1 / 0.6 {
                y1 = y1.max(*v * 1.05);
                y0 = y0.min(*v);
            }
        }
        let pad = 0.06 * (y1 - y0).max(1e-12);
        // room at the top for the staggered labels of the vertical markers
        let top = if vlines.is_empty() { pad } else { 4.0 * pad };
        let (y0, y1) = (
            if y0 >= 0.0 {
                (y0 - pad).max(0.0)
            } else {
                y0 - pad
            },
            y1 + top,
        );
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(12)
            // room for half of the last x tick label, which is centred on the right edge
            .margin_right(36)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        chart
            .configure_mesh()
            .x_desc(xlabel)
            .y_desc(ylabel)
            .label_style(("sans-serif", 14))
            .light_line_style(RGBColor(238, 238, 238))
            .draw()
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        for (i, s) in series.iter().enumerate() {
            let color = PALETTE[i % PALETTE.len()].to_rgba();
            if let (Some(lo), Some(hi)) = (&s.lo, &s.hi) {
                let mut pts: Vec<(f64, f64)> =
                    s.x.iter().copied().zip(hi.iter().copied()).collect();
                pts.extend(s.x.iter().copied().zip(lo.iter().copied()).rev());
                if lo.iter().zip(hi).any(|(a, b)| b > a) {
                    chart
                        .draw_series(std::iter::once(Polygon::new(pts, color.mix(0.18).filled())))
                        .map_err(|e| anyhow::anyhow!("{e}"))?;
                }
            }
            let line: Vec<(f64, f64)> = s.x.iter().copied().zip(s.y.iter().copied()).collect();
            chart
                .draw_series(LineSeries::new(line.clone(), color.stroke_width(2)))
                .map_err(|e| anyhow::anyhow!("{e}"))?
                .label(s.name.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
            if line.len() <= 60 {
                chart
                    .draw_series(line.iter().map(|&p| Circle::new(p, 3, color.filled())))
                    .map_err(|e| anyhow::anyhow!("{e}"))?;
            }
        }
        // limit labels sit above their line, right-aligned at the right edge; a label closer
        // than a text line to the previous one goes to the left edge instead
        let px_per_unit = 420.0 / (y1 - y0);
        let mut last_right: Option<f64> = None;
        for (i, (v, label)) in limits.iter().enumerate() {
            if *v > y1 || *v < y0 {
                continue;
            }
            let style = RGBColor(200, 30, 30)
                .mix(0.85 - 0.15 * i as f64)
                .stroke_width(1);
            chart
                .draw_series(DashedLineSeries::new(vec![(x0, *v), (x1, *v)], 6, 4, style))
                .map_err(|e| anyhow::anyhow!("{e}"))?;
            let crowded = last_right.is_some_and(|u| (v - u).abs() * px_per_unit < 16.0);
            let (x, hpos) = if crowded {
                (x0 + 0.01 * (x1 - x0), HPos::Left)
            } else {
                last_right = Some(*v);
                (x1 - 0.01 * (x1 - x0), HPos::Right)
            };
            let font = ("sans-serif", 12)
                .into_font()
                .color(&RGBColor(170, 20, 20))
                .pos(Pos::new(hpos, VPos::Bottom));
            chart
                .draw_series(std::iter::once(Text::new(
                    label.clone(),
                    (x, *v + 3.0 / px_per_unit),
                    font,
                )))
                .map_err(|e| anyhow::anyhow!("{e}"))?;
        }
        // vertical markers (critical speeds): labels staggered downwards so that neighbours
        // never overlap
        for (k, (v, label)) in vlines.iter().enumerate() {
            if *v < x0 || *v > x1 {
                continue;
            }
            let style = RGBColor(40, 40, 160).mix(0.7).stroke_width(1);
            chart
                .draw_series(DashedLineSeries::new(vec![(*v, y0), (*v, y1)], 4, 4, style))
                .map_err(|e| anyhow::anyhow!("{e}"))?;
            let right_half = *v > x0 + 0.5 * (x1 - x0);
            let font = ("sans-serif", 12)
                .into_font()
                .color(&RGBColor(40, 40, 160))
                .pos(Pos::new(
                    if right_half { HPos::Right } else { HPos::Left },
                    VPos::Top,
                ));
            let dx = 0.005 * (x1 - x0);
            chart
                .draw_series(std::iter::once(Text::new(
                    label.clone(),
                    (
                        if right_half { *v - dx } else { *v + dx },
                        y1 - (6.0 + 18.0 * k as f64) / px_per_unit,
                    ),
                    font,
                )))
                .map_err(|e| anyhow::anyhow!("{e}"))?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            // out of the way of the critical-speed labels at the top
            .position(if vlines.is_empty() {
                SeriesLabelPosition::UpperLeft
            } else {
                SeriesLabelPosition::LowerRight
            })
            .draw()
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        root.present().map_err(|e| anyhow::anyhow!("{e}"))?;
    }
    Ok(svg)
}

/// One group of bars (e.g. the first-order indices) over the categories of a bar chart, with
/// optional error bars.
pub struct Bars {
    pub name: String,
    pub y: Vec<f64>,
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
}

/// Draw a grouped bar chart with error bars as an SVG string: one group of bars per category
/// (x axis), one colour per [`Bars`].
pub fn bars_svg(
    title: &str,
    ylabel: &str,
    categories: &[String],
    groups: &[Bars],
) -> anyhow::Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (860, 460)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| anyhow::anyhow!("{e}"))?;
        let vals = groups
            .iter()
            .flat_map(|g| g.y.iter().chain(&g.lo).chain(&g.hi).copied())
            .filter(|v| v.is_finite());
        let (lo, hi) = vals.fold((0.0f64, 1.0f64), |(a, b), v| (a.min(v), b.max(v)));
        let n = categories.len().max(1);
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..n as f64, (lo - 0.05)..(hi + 0.1))
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        let cats = categories.to_vec();
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(n * 2 + 1)
            .x_label_formatter(&move |x: &f64| {
                let i = x.floor() as usize;
                if (x - i as f64 - 0.5).abs() < 1e-6 {
                    cats.get(i).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            })
            .y_desc(ylabel)
            .label_style(("sans-serif", 13))
            .light_line_style(RGBColor(238, 238, 238))
            .draw()
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        let ng = groups.len().max(1) as f64;
        let width = 0.8 / ng;
        for (gi, g) in groups.iter().enumerate() {
            let color = PALETTE[gi % PALETTE.len()];
            let x = |c: usize| c as f64 + 0.1 + gi as f64 * width;
            chart
                .draw_series(g.y.iter().enumerate().filter(|(_, y)| y.is_finite()).map(
                    |(c, &y)| {
                        Rectangle::new(
                            [(x(c), 0.0), (x(c) + width * 0.9, y)],
                            color.mix(0.8).filled(),
                        )
                    },
                ))
                .map_err(|e| anyhow::anyhow!("{e}"))?
                .label(g.name.clone())
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 14, y + 5)], color.filled())
                });
            for c in 0..g.y.len() {
                let (l, h) = (g.lo[c], g.hi[c]);
                if l.is_finite() && h.is_finite() {
                    let xm = x(c) + width * 0.45;
                    chart
                        .draw_series(std::iter::once(PathElement::new(
                            vec![(xm, l), (xm, h)],
                            BLACK.stroke_width(1),
                        )))
                        .map_err(|e| anyhow::anyhow!("{e}"))?;
                }
            }
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        root.present().map_err(|e| anyhow::anyhow!("{e}"))?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every centred text of `svg` (tick labels) lies within the picture, its width estimated
    /// at 0.6 em per character (a generous sans-serif average for digits).
    fn centred_texts_fit(svg: &str, width: f64) -> Vec<String> {
        let mut out = Vec::new();
        for t in svg.split("<text").skip(1) {
            let head = &t[..t.find('>').unwrap()];
            if !head.contains("text-anchor=\"middle\"") {
                continue;
            }
            let attr = |k: &str| -> f64 {
                let i = head.find(&format!("{k}=\"")).unwrap() + k.len() + 2;
                head[i..i + head[i..].find('"').unwrap()].parse().unwrap()
            };
            let text = t[t.find('>').unwrap() + 1..t.find("</text>").unwrap()].trim();
            let half = 0.3 * attr("font-size") * text.chars().count() as f64;
            let x = attr("x");
            if x - half < 0.0 || x + half > width {
                out.push(format!("{text:?} at x = {x} (half width {half})"));
            }
        }
        out
    }

    #[test]
    fn the_last_x_tick_label_is_not_clipped() {
        // a viaduct's speed axis: 40 … 120 m/s, the last tick on the right edge
        for x1 in [120.0, 1200.0, 100000.0] {
            let series = [Series {
                name: "s".into(),
                x: vec![40.0, x1],
                y: vec![0.1, 0.2],
                lo: None,
                hi: None,
            }];
            let svg = plot_svg("t", "v [m/s]", "a", &series, &[], &[]).unwrap();
            let bad = centred_texts_fit(&svg, 860.0);
            assert!(bad.is_empty(), "x1 = {x1}: labels outside: {bad:?}");
        }
    }
}
