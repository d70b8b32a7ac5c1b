//! SVG rendering of a [`Figure`].

use super::ticks::{label, linear_ticks, log_ticks};
use super::{DASHES, Figure, PALETTE, Panel, Scale, Series, Style};
use crate::compare::decimate::min_max_indices;
use std::fmt::Write as _;

/// Escapes text for SVG/XML content and attributes.
#[must_use]
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c if c.is_control() => {}
            c => out.push(c),
        }
    }
    out
}

const FONT: &str = "DejaVu Sans, Helvetica, Arial, sans-serif";
const LEFT: f64 = 78.0;
const RIGHT: f64 = 18.0;
const TITLE: f64 = 34.0;
const BOTTOM: f64 = 46.0;
const GAP: f64 = 14.0;

/// One axis: its data range after padding to ticks, and the ticks.
struct Axis {
    scale: Scale,
    lo: f64,
    hi: f64,
    ticks: Vec<f64>,
    step: f64,
}

impl Axis {
    fn new(values: impl Iterator<Item = f64>, scale: Scale, target: usize) -> Self {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for v in values.filter(|v| v.is_finite() && (scale == Scale::Linear || *v > 0.0)) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
        if !lo.is_finite() {
            (lo, hi) = if scale == Scale::Log {
                (1.0, 10.0)
            } else {
                (0.0, 1.0)
            };
        }
        let (ticks, lo, hi) = match scale {
            Scale::Linear => linear_ticks(lo, hi, target),
            Scale::Log => log_ticks(lo, hi),
        };
        let step = if ticks.len() > 1 {
            ticks[1] - ticks[0]
        } else {
            1.0
        };
        Self {
            scale,
            lo,
            hi,
            ticks,
            step,
        }
    }

    /// Position of `v` as a fraction of the axis length, `None` when it cannot be drawn.
    fn fraction(&self, v: f64) -> Option<f64> {
        match self.scale {
            Scale::Linear => v.is_finite().then(|| (v - self.lo) / (self.hi - self.lo)),
            Scale::Log => (v.is_finite() && v > 0.0)
                .then(|| (v.log10() - self.lo.log10()) / (self.hi.log10() - self.lo.log10())),
        }
    }

    /// The axis of `n` named positions 0, 1, …, n − 1.
    fn categories(n: usize) -> Self {
        Self {
            scale: Scale::Linear,
            lo: -0.5,
            hi: n as f64 - 0.5,
            ticks: (0..n).map(|k| k as f64).collect(),
            step: 1.0,
        }
    }

    fn tick_label(&self, v: f64) -> String {
        match self.scale {
            Scale::Linear => label(v, self.step),
            Scale::Log => label(v, v),
        }
    }
}

fn render_panel(out: &mut String, panel: &Panel, x0: f64, y0: f64, w: f64, h: f64) {
    let all_x = panel.series.iter().flat_map(|s| s.x.iter().copied());
    let all_y = panel.series.iter().flat_map(|s| {
        let ranges = s.y_range.iter().flat_map(|(lo, hi)| [*lo, *hi]);
        s.y.iter().copied().chain(ranges)
    });
    let xa = if panel.x_categories.is_empty() {
        Axis::new(all_x, panel.x_scale, ((w / 90.0) as usize).max(2))
    } else {
        Axis::categories(panel.x_categories.len())
    };
    let ya = Axis::new(all_y, panel.y_scale, ((h / 45.0) as usize).max(2));
    let px = |f: f64| x0 + f * w;
    let py = |f: f64| y0 + h - f * h;
    let _ = write!(
        out,
        r##"<rect x="{x0:.2}" y="{y0:.2}" width="{w:.2}" height="{h:.2}" fill="#ffffff" stroke="#444444" stroke-width="1"/>"##
    );
    for &t in &xa.ticks {
        if let Some(f) = xa.fraction(t).filter(|f| (-1e-9..=1.0 + 1e-9).contains(f)) {
            let x = px(f);
            if let Some(name) = panel.x_categories.get(t as usize) {
                let name: String = name.chars().take(24).collect();
                let y = y0 + h + 14.0;
                let _ = write!(
                    out,
                    r##"<text x="{x:.2}" y="{y:.2}" font-size="11" text-anchor="end" fill="#222222" transform="rotate(-30 {x:.2} {y:.2})">{}</text>"##,
                    escape(&name)
                );
                continue;
            }
            let _ = write!(
                out,
                r##"<line x1="{x:.2}" y1="{y0:.2}" x2="{x:.2}" y2="{:.2}" stroke="#e3e3e3" stroke-width="1"/><text x="{x:.2}" y="{:.2}" font-size="12" text-anchor="middle" fill="#222222">{}</text>"##,
                y0 + h,
                y0 + h + 16.0,
                escape(&xa.tick_label(t))
            );
        }
    }
    for &t in &ya.ticks {
        if let Some(f) = ya.fraction(t).filter(|f| (-1e-9..=1.0 + 1e-9).contains(f)) {
            let y = py(f);
            let _ = write!(
                out,
                r##"<line x1="{x0:.2}" y1="{y:.2}" x2="{:.2}" y2="{y:.2}" stroke="#e3e3e3" stroke-width="1"/><text x="{:.2}" y="{:.2}" font-size="12" text-anchor="end" fill="#222222">{}</text>"##,
                x0 + w,
                x0 - 6.0,
                y + 4.0,
                escape(&ya.tick_label(t))
            );
        }
    }
    let _ = write!(
        out,
        r##"<text x="{:.2}" y="{:.2}" font-size="13" text-anchor="middle" fill="#111111">{}</text>"##,
        x0 + w / 2.0,
        y0 + h + 34.0,
        escape(&panel.x_label)
    );
    let (lx, ly) = (x0 - 60.0, y0 + h / 2.0);
    let _ = write!(
        out,
        r##"<text x="{lx:.2}" y="{ly:.2}" font-size="13" text-anchor="middle" fill="#111111" transform="rotate(-90 {lx:.2} {ly:.2})">{}</text>"##,
        escape(&panel.y_label)
    );
    let budget = (w as usize * 2).max(16);
    for (i, s) in panel.series.iter().enumerate() {
        let colour = PALETTE[i % PALETTE.len()];
        let dash = DASHES[i % DASHES.len()];
        let keep = min_max_indices(&s.y, budget);
        let mut segments: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
        for &k in &keep {
            match (xa.fraction(s.x[k]), ya.fraction(s.y[k])) {
                (Some(fx), Some(fy)) => {
                    let point = (px(fx.clamp(-0.05, 1.05)), py(fy.clamp(-0.05, 1.05)));
                    if let Some(seg) = segments.last_mut() {
                        seg.push(point);
                    }
                }
                _ => segments.push(Vec::new()),
            }
        }
        let at = |k: usize, y: f64| match (xa.fraction(s.x[k]), ya.fraction(y)) {
            (Some(fx), Some(fy)) => Some((px(fx.clamp(-0.05, 1.05)), py(fy.clamp(-0.05, 1.05)))),
            _ => None,
        };
        if s.style == Style::Points {
            draw_points(out, s, colour, &at);
            continue;
        }
        if s.y_range.len() == s.x.len() && !s.x.is_empty() {
            draw_band(out, s, colour, &at);
        }
        let dash_attr = if dash.is_empty() {
            String::new()
        } else {
            format!(r#" stroke-dasharray="{dash}""#)
        };
        for seg in segments.iter().filter(|s| s.len() > 1) {
            out.push_str(r#"<polyline fill="none" stroke=""#);
            out.push_str(colour);
            let _ = write!(out, r#"" stroke-width="1.6"{dash_attr} points=""#);
            for (j, (x, y)) in seg.iter().enumerate() {
                if j > 0 {
                    out.push(' ');
                }
                let _ = write!(out, "{x:.2},{y:.2}");
            }
            out.push_str(r#""/>"#);
        }
    }
    let labelled: Vec<_> = panel
        .series
        .iter()
        .enumerate()
        .filter(|(_, s)| !s.label.is_empty())
        .collect();
    if !labelled.is_empty() {
        let longest = labelled
            .iter()
            .map(|(_, s)| s.label.chars().count().min(40))
            .max()
            .unwrap_or(0);
        let bw = 40.0 + longest as f64 * 7.0;
        let bh = 8.0 + labelled.len() as f64 * 18.0;
        let (bx, by) = (x0 + w - bw - 8.0, y0 + 8.0);
        let _ = write!(
            out,
            r##"<rect x="{bx:.2}" y="{by:.2}" width="{bw:.2}" height="{bh:.2}" fill="#ffffff" fill-opacity="0.9" stroke="#999999" stroke-width="0.8"/>"##
        );
        for (row, (i, s)) in labelled.iter().enumerate() {
            let y = by + 16.0 + row as f64 * 18.0;
            let dash = DASHES[i % DASHES.len()];
            let dash_attr = if dash.is_empty() {
                String::new()
            } else {
                format!(r#" stroke-dasharray="{dash}""#)
            };
            let text: String = s.label.chars().take(40).collect();
            let _ = write!(
                out,
                r##"<line x1="{:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}" stroke="{}" stroke-width="2"{dash_attr}/><text x="{:.2}" y="{:.2}" font-size="12" fill="#111111">{}</text>"##,
                bx + 6.0,
                y - 4.0,
                bx + 30.0,
                y - 4.0,
                PALETTE[i % PALETTE.len()],
                bx + 36.0,
                y,
                escape(&text)
            );
        }
    }
}

/// Markers with their error bars.
fn draw_points(
    out: &mut String,
    s: &Series,
    colour: &str,
    at: &dyn Fn(usize, f64) -> Option<(f64, f64)>,
) {
    for k in 0..s.x.len().min(s.y.len()) {
        if let Some(&(lo, hi)) = s.y_range.get(k)
            && let (Some((x, y_lo)), Some((_, y_hi))) = (at(k, lo), at(k, hi))
        {
            let _ = write!(
                out,
                r#"<path d="M{x:.2} {y_lo:.2}V{y_hi:.2}M{:.2} {y_lo:.2}H{:.2}M{:.2} {y_hi:.2}H{:.2}" stroke="{colour}" stroke-width="1.4" fill="none"/>"#,
                x - 4.0,
                x + 4.0,
                x - 4.0,
                x + 4.0
            );
        }
        if let Some((x, y)) = at(k, s.y[k]) {
            let _ = write!(
                out,
                r##"<circle cx="{x:.2}" cy="{y:.2}" r="4" fill="{colour}" stroke="#ffffff" stroke-width="1"/>"##
            );
        }
    }
}

/// The shaded band between the low and high ends of `y_range`.
fn draw_band(
    out: &mut String,
    s: &Series,
    colour: &str,
    at: &dyn Fn(usize, f64) -> Option<(f64, f64)>,
) {
    let upper = (0..s.x.len()).filter_map(|k| at(k, s.y_range[k].1));
    let lower = (0..s.x.len()).rev().filter_map(|k| at(k, s.y_range[k].0));
    let points: Vec<String> = upper
        .chain(lower)
        .map(|(x, y)| format!("{x:.2},{y:.2}"))
        .collect();
    if points.len() > 2 {
        let _ = write!(
            out,
            r#"<polygon points="{}" fill="{colour}" fill-opacity="0.18" stroke="none"/>"#,
            points.join(" ")
        );
    }
}

/// The figure as a standalone SVG document.
#[must_use]
pub fn render_svg(figure: &Figure) -> String {
    let (width, height) = (f64::from(figure.width), f64::from(figure.height));
    let mut out = String::with_capacity(64 * 1024);
    let _ = write!(
        out,
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{}" height="{}" viewBox="0 0 {} {}" font-family="{FONT}"><rect width="100%" height="100%" fill="#ffffff"/>"##,
        figure.width, figure.height, figure.width, figure.height
    );
    let _ = write!(
        out,
        r##"<text x="{:.2}" y="22" font-size="15" font-weight="bold" text-anchor="middle" fill="#111111">{}</text>"##,
        width / 2.0,
        escape(&figure.title)
    );
    let total_weight: f64 = figure.panels.iter().map(|p| p.weight.max(0.1)).sum();
    let usable = height - TITLE - figure.panels.len() as f64 * (BOTTOM + GAP) + GAP;
    let mut y = TITLE;
    for panel in &figure.panels {
        let h = (usable * panel.weight.max(0.1) / total_weight).max(40.0);
        render_panel(&mut out, panel, LEFT, y, width - LEFT - RIGHT, h);
        y += h + BOTTOM + GAP;
    }
    out.push_str("</svg>");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn figure(label: &str) -> Figure {
        Figure {
            title: "free vibration <k_s = 200>".into(),
            width: 800,
            height: 500,
            panels: vec![Panel {
                x_label: "time t [s]".into(),
                y_label: "sprung displacement z_s [m]".into(),
                x_scale: Scale::Linear,
                y_scale: Scale::Linear,
                x_categories: Vec::new(),
                weight: 1.0,
                series: vec![Series {
                    label: label.into(),
                    x: (0..1000).map(|k| k as f64 * 0.01).collect(),
                    y: (0..1000).map(|k| (k as f64 * 0.1).sin()).collect(),
                    ..Series::default()
                }],
            }],
        }
    }

    #[test]
    fn user_text_is_escaped_everywhere() {
        let svg = render_svg(&figure("<script>alert('x')</script> & co"));
        assert!(!svg.contains("<script>"));
        assert!(svg.contains("&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt; &amp; co"));
        assert!(svg.contains("free vibration &lt;k_s = 200&gt;"));
    }

    #[test]
    fn rendering_is_deterministic_and_labels_axes() {
        let a = render_svg(&figure("sim"));
        assert_eq!(a, render_svg(&figure("sim")));
        assert!(a.contains("time t [s]") && a.contains("sprung displacement z_s [m]"));
        assert!(a.contains("<polyline"));
    }

    #[test]
    fn non_finite_points_break_the_line_instead_of_breaking_the_file() {
        let mut f = figure("gap");
        f.panels[0].series[0].y[500] = f64::NAN;
        let svg = render_svg(&f);
        assert_eq!(svg.matches("<polyline").count(), 2);
        assert!(!svg.contains("NaN"));
    }
}
