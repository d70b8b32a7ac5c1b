//! The figures the API serves: a run's time history or spectrum, and a comparison with an
//! optional residual panel.

use super::{Figure, Panel, Scale, Series};

/// Default figure size [px].
pub const DEFAULT_SIZE: (u32, u32) = (900, 520);

/// A time-history figure of one or more series sharing a y quantity.
#[must_use]
pub fn time_figure(title: &str, y_label: &str, series: Vec<Series>, size: (u32, u32)) -> Figure {
    Figure {
        title: title.to_string(),
        width: size.0,
        height: size.1,
        panels: vec![Panel {
            x_label: "time t [s]".into(),
            y_label: y_label.to_string(),
            x_scale: Scale::Linear,
            y_scale: Scale::Linear,
            series,
            x_categories: Vec::new(),
            weight: 1.0,
        }],
    }
}

/// Highest frequency shown on a spectrum: five times the highest peak, at least 5 Hz, at
/// most the highest bin [Hz].
#[must_use]
pub fn spectrum_span_hz(f_hz: &[f64], series: &[&[f64]]) -> f64 {
    let top = f_hz.last().copied().unwrap_or(1.0);
    let peak = series
        .iter()
        .filter_map(|a| {
            a.iter()
                .enumerate()
                .skip(1)
                .max_by(|x, y| x.1.total_cmp(y.1))
                .map(|(k, _)| f_hz[k])
        })
        .fold(0.0, f64::max);
    (5.0 * peak).max(5.0).min(top)
}

/// An amplitude-spectrum figure on a shared frequency axis.
#[must_use]
pub fn spectrum_figure(
    title: &str,
    amplitude_label: &str,
    f_hz: &[f64],
    series: Vec<(String, Vec<f64>)>,
    size: (u32, u32),
) -> Figure {
    let views: Vec<&[f64]> = series.iter().map(|(_, a)| a.as_slice()).collect();
    let span = spectrum_span_hz(f_hz, &views);
    let shown = f_hz
        .iter()
        .take_while(|f| **f <= span)
        .count()
        .max(2)
        .min(f_hz.len());
    Figure {
        title: title.to_string(),
        width: size.0,
        height: size.1,
        panels: vec![Panel {
            x_label: "frequency f [Hz]".into(),
            y_label: amplitude_label.to_string(),
            x_scale: Scale::Linear,
            y_scale: Scale::Linear,
            series: series
                .into_iter()
                .map(|(label, a)| Series {
                    label,
                    x: f_hz[..shown].to_vec(),
                    y: a[..shown.min(a.len())].to_vec(),
                    ..Series::default()
                })
                .collect(),
            x_categories: Vec::new(),
            weight: 1.0,
        }],
    }
}

/// Overlaid traces and, with `residuals`, a panel of each run minus the reference.
#[must_use]
pub fn comparison_figure(
    title: &str,
    y_label: &str,
    t: &[f64],
    traces: Vec<(String, Vec<f64>)>,
    reference: usize,
    residuals: bool,
    size: (u32, u32),
) -> Figure {
    let mut panels = vec![Panel {
        x_label: "time t [s] (aligned to the reference)".into(),
        y_label: y_label.to_string(),
        x_scale: Scale::Linear,
        y_scale: Scale::Linear,
        series: traces
            .iter()
            .map(|(label, y)| Series {
                label: label.clone(),
                x: t.to_vec(),
                y: y.clone(),
                ..Series::default()
            })
            .collect(),
        x_categories: Vec::new(),
        weight: 2.0,
    }];
    if residuals && traces.len() > 1 {
        let base = &traces[reference].1;
        panels.push(Panel {
            x_label: "time t [s]".into(),
            y_label: "residual (run − reference)".into(),
            x_scale: Scale::Linear,
            y_scale: Scale::Linear,
            series: traces
                .iter()
                .enumerate()
                .map(|(i, (label, y))| Series {
                    label: if i == reference {
                        String::new()
                    } else {
                        label.clone()
                    },
                    x: t.to_vec(),
                    y: if i == reference {
                        Vec::new()
                    } else {
                        y.iter().zip(base).map(|(a, b)| a - b).collect()
                    },
                    ..Series::default()
                })
                .collect(),
            x_categories: Vec::new(),
            weight: 1.0,
        });
    }
    Figure {
        title: title.to_string(),
        width: size.0,
        height: size.1,
        panels,
    }
}
