//! The class view's figures: measured against model natural frequency, damping ratio per
//! team, and the overlay of every team's mean aligned free-vibration track. Team names are
//! user text, escaped by the renderer like every label.

use super::{Figure, Panel, Scale, Series, Style};
use crate::analysis::TestKind;
use crate::class::{ClassSummary, Estimate, MeanTrace, SummaryRow};

/// The interval of an estimate to draw: its 95 % interval, or the mean alone.
fn range(e: &Estimate) -> (f64, f64) {
    e.ci95.unwrap_or((e.mean, e.mean))
}

fn spring_label(row: &SummaryRow) -> String {
    let spring = row.condition.k_s_n_m.map_or_else(
        || "k_s not stated".to_string(),
        |k| format!("k_s = {k} N/m"),
    );
    match row.condition.load_kg.filter(|l| *l > 0.0) {
        Some(load) => format!("{spring}, {load} kg"),
        None => spring,
    }
}

fn panel(x_label: &str, y_label: &str, series: Vec<Series>, x_categories: Vec<String>) -> Panel {
    Panel {
        x_label: x_label.into(),
        y_label: y_label.into(),
        x_scale: Scale::Linear,
        y_scale: Scale::Linear,
        series,
        x_categories,
        weight: 1.0,
    }
}

fn free_rows(summary: &ClassSummary) -> impl Iterator<Item = &SummaryRow> {
    summary
        .rows
        .iter()
        .filter(|r| r.condition.test == TestKind::Free)
}

/// Measured (mean, 95 % interval) against model natural frequency, one marker series per
/// team (a point per spring), with the 1:1 line.
#[must_use]
pub fn frequency_figure(summary: &ClassSummary, size: (u32, u32)) -> Figure {
    let mut series: Vec<Series> = Vec::new();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for row in free_rows(summary) {
        let (Some(measured), Some(model)) = (row.frequency_hz, row.model_frequency_hz) else {
            continue;
        };
        let (a, b) = range(&measured);
        lo = lo.min(model).min(a);
        hi = hi.max(model).max(b);
        if series.last().is_none_or(|s| s.label != row.team) {
            series.push(Series {
                label: row.team.clone(),
                style: Style::Points,
                ..Series::default()
            });
        }
        if let Some(s) = series.last_mut() {
            s.x.push(model);
            s.y.push(measured.mean);
            s.y_range.push((a, b));
        }
    }
    if lo.is_finite() {
        series.insert(
            0,
            Series {
                label: "measured = model".into(),
                x: vec![lo, hi],
                y: vec![lo, hi],
                ..Series::default()
            },
        );
    }
    Figure {
        title: "natural frequency: measured against model".into(),
        width: size.0,
        height: size.1,
        panels: vec![panel(
            "model natural frequency f_n [Hz]",
            "measured natural frequency f_n [Hz] (95 % interval)",
            series,
            Vec::new(),
        )],
    }
}

/// Measured damping ratio (mean, 95 % interval) per team, one marker series per spring,
/// the teams along the horizontal axis.
#[must_use]
pub fn damping_figure(summary: &ClassSummary, size: (u32, u32)) -> Figure {
    let mut teams: Vec<String> = Vec::new();
    let mut springs: Vec<(String, Series)> = Vec::new();
    for row in free_rows(summary) {
        let Some(zeta) = row.damping_ratio else {
            continue;
        };
        if teams.last() != Some(&row.team) {
            teams.push(row.team.clone());
        }
        let label = spring_label(row);
        let index = springs
            .iter()
            .position(|(l, _)| *l == label)
            .unwrap_or_else(|| {
                springs.push((
                    label.clone(),
                    Series {
                        label,
                        style: Style::Points,
                        ..Series::default()
                    },
                ));
                springs.len() - 1
            });
        let s = &mut springs[index].1;
        // Springs side by side within a team's slot.
        s.x.push((teams.len() - 1) as f64 + 0.12 * index as f64);
        s.y.push(zeta.mean);
        s.y_range.push(range(&zeta));
    }
    Figure {
        title: "damping ratio per team".into(),
        width: size.0,
        height: size.1,
        panels: vec![panel(
            "team",
            "damping ratio ζ [-] (95 % interval)",
            springs.into_iter().map(|(_, s)| s).collect(),
            teams,
        )],
    }
}

/// Every team's mean free-vibration track, aligned at release, as displacement from rest.
#[must_use]
pub fn overlay_figure(traces: &[(String, MeanTrace)], size: (u32, u32)) -> Figure {
    let series = traces
        .iter()
        .map(|(label, trace)| Series {
            label: label.clone(),
            x: trace.t_s.clone(),
            y: trace.mean_m.clone(),
            ..Series::default()
        })
        .collect();
    Figure {
        title: "free vibration of every team (mean track)".into(),
        width: size.0,
        height: size.1,
        panels: vec![panel(
            "time since release t [s]",
            "sprung displacement from rest z_s [m]",
            series,
            Vec::new(),
        )],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::class::summarise;
    use crate::class::summary::tests::free_run;
    use crate::plot::png::svg_to_png;
    use crate::plot::render_svg;

    fn summary(team: &str) -> ClassSummary {
        let mut runs: Vec<_> = (0..3)
            .map(|k| free_run(team, k, 200.0, 1.70 + 0.01 * k as f64, 0.2))
            .collect();
        runs.extend((0..3).map(|k| free_run("B", k, 400.0, 2.40 + 0.01 * k as f64, 0.15)));
        summarise(&runs)
    }

    #[test]
    fn a_team_named_script_is_escaped_in_every_figure() {
        let s = summary("<script>x</script>");
        let trace = MeanTrace {
            tracks: 1,
            t_s: vec![0.0, 0.1, 0.2],
            mean_m: vec![0.1, 0.0, -0.05],
            sd_m: None,
        };
        for figure in [
            frequency_figure(&s, (800, 500)),
            damping_figure(&s, (800, 500)),
            overlay_figure(&[(s.rows[0].team.clone(), trace)], (800, 500)),
        ] {
            let svg = render_svg(&figure);
            assert!(!svg.contains("<script"), "{svg}");
            assert!(svg.contains("&lt;script&gt;x&lt;/script&gt;"));
            assert_eq!(&svg_to_png(&svg).unwrap()[1..4], b"PNG");
        }
    }

    #[test]
    fn the_frequency_figure_has_a_marker_and_error_bar_per_team_and_spring() {
        let svg = render_svg(&frequency_figure(&summary("A"), (800, 500)));
        assert_eq!(svg.matches("<circle").count(), 2);
        assert_eq!(svg.matches("<path d=\"M").count(), 2);
        assert!(svg.contains("measured = model") && svg.contains("<polyline"));
        let damping = render_svg(&damping_figure(&summary("A"), (800, 500)));
        assert_eq!(damping.matches("<circle").count(), 2);
        assert!(damping.contains("k_s = 400 N/m") && damping.contains(">A</text>"));
    }
}
