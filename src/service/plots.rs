//! Plots of a run and of a comparison, drawn by the core's figure builders and rendered
//! as SVG or PNG on a blocking thread.

use super::compare::Compared;
use super::{Actor, Service, ServiceError, blocking, runs::pick_channel};
use crate::analysis::amplitude_spectrum;
use crate::compare::decimate::min_max_indices;
use crate::model::channels::Channel;
use crate::plot::figures::{DEFAULT_SIZE, comparison_figure, spectrum_figure, time_figure};
use crate::plot::png::svg_to_png;
use crate::plot::{Figure, SIZE_RANGE, Series, render_svg};
use crate::store::RunId;
use crate::wire::compare::CompareSpec;
use serde::Deserialize;

/// What a plot shows on its horizontal axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum Domain {
    /// The signal against time.
    Time,
    /// Its amplitude spectrum against frequency.
    Frequency,
}

/// The file format of a plot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Encoding {
    Svg,
    Png,
}

impl Encoding {
    #[must_use]
    pub fn media_type(self) -> &'static str {
        match self {
            Self::Svg => "image/svg+xml",
            Self::Png => "image/png",
        }
    }
}

/// The size of a plot in pixels, from optional `width` and `height`.
///
/// # Errors
/// A bad `width` or `height` outside [`SIZE_RANGE`].
pub fn plot_size(width: Option<u32>, height: Option<u32>) -> Result<(u32, u32), ServiceError> {
    let check = |v: Option<u32>, default: u32, name: &'static str| match v {
        None => Ok(default),
        Some(v) if (SIZE_RANGE.0..=SIZE_RANGE.1).contains(&v) => Ok(v),
        Some(_) => Err(ServiceError::parameter(
            name,
            format!("{name} must be {} to {} pixels", SIZE_RANGE.0, SIZE_RANGE.1),
        )),
    };
    Ok((
        check(width, DEFAULT_SIZE.0, "width")?,
        check(height, DEFAULT_SIZE.1, "height")?,
    ))
}

/// Renders a figure.
///
/// # Errors
/// `internal` when the PNG rasteriser fails.
pub async fn render(figure: Figure, encoding: Encoding) -> Result<Vec<u8>, ServiceError> {
    blocking(move || {
        let svg = render_svg(&figure);
        match encoding {
            Encoding::Svg => Ok(svg.into_bytes()),
            Encoding::Png => svg_to_png(&svg),
        }
    })
    .await?
    .map_err(|e| ServiceError::Internal(format!("plot rendering failed: {e}")))
}

impl Service {
    /// A run's channel (default `z_s`) against time, or its spectrum. Displacements of a
    /// simulated release are drawn as absolute heights.
    ///
    /// # Errors
    /// `not_found`, `not_ready`, a bad `channel`, or a signal without a spectrum.
    pub async fn run_plot(
        &self,
        actor: &Actor,
        id: &RunId,
        channel: Option<&str>,
        domain: Domain,
        size: (u32, u32),
    ) -> Result<Figure, ServiceError> {
        let run = self.run(actor, id).await?;
        let channel = pick_channel(&run, channel)?;
        let series = self.series(&run, &[Channel::T, channel], None).await?;
        let (Some(t), Some(y)) = (series.channel(Channel::T), series.channel(channel)) else {
            return Err(ServiceError::Internal("a loaded channel is missing".into()));
        };
        let offset = run
            .offset_m()
            .filter(|_| matches!(channel, Channel::ZS | Channel::ZU))
            .unwrap_or(0.0);
        let title = format!("{} ({})", run.meta.name, run.kind().name());
        match domain {
            Domain::Time => {
                // Only the samples the drawing keeps are copied: two per pixel column.
                let keep = min_max_indices(&y, 2 * SIZE_RANGE.1 as usize);
                Ok(time_figure(
                    &title,
                    &channel.axis_label(),
                    vec![Series {
                        label: String::new(),
                        x: keep.iter().map(|&k| t[k]).collect(),
                        y: keep.iter().map(|&k| y[k] + offset).collect(),
                        ..Series::default()
                    }],
                    size,
                ))
            }
            Domain::Frequency => {
                let t = t.into_owned();
                let y: Vec<f64> = y.iter().map(|v| v + offset).collect();
                let s = blocking(move || amplitude_spectrum(&t, &y, 8192))
                    .await?
                    .map_err(|e| ServiceError::parameter("channel", format!("no spectrum: {e}")))?;
                Ok(spectrum_figure(
                    &title,
                    &format!("amplitude of {} [{}]", channel.name(), channel.unit()),
                    &s.frequencies_hz,
                    vec![(String::new(), s.amplitudes_m)],
                    size,
                ))
            }
        }
    }

    /// The overlay of a comparison (with residuals when asked), or its spectra.
    ///
    /// # Errors
    /// As [`Service::compare`].
    pub async fn compare_plot(
        &self,
        actor: &Actor,
        spec: &CompareSpec,
        domain: Domain,
        residuals: bool,
        size: (u32, u32),
    ) -> Result<Figure, ServiceError> {
        let compared = self.compare(actor, spec).await?;
        Ok(comparison_plot(compared, domain, residuals, size))
    }
}

fn comparison_plot(
    compared: Compared,
    domain: Domain,
    residuals: bool,
    size: (u32, u32),
) -> Figure {
    let labels: Vec<String> = compared
        .names
        .iter()
        .enumerate()
        .map(|(i, n)| {
            if i == compared.reference {
                format!("{n} (reference)")
            } else {
                n.clone()
            }
        })
        .collect();
    let channel = compared.channel;
    let title = format!("comparison of {}", channel.name());
    match domain {
        Domain::Time => comparison_figure(
            &title,
            &channel.axis_label(),
            &compared.comparison.grid.times(),
            labels.into_iter().zip(compared.comparison.values).collect(),
            compared.reference,
            residuals,
            size,
        ),
        Domain::Frequency => {
            let spectra = compared.response.spectra;
            let series = compared
                .response
                .runs
                .iter()
                .zip(labels)
                .filter_map(|(r, label)| {
                    spectra
                        .amplitudes
                        .get(&r.compared.id)
                        .map(|a| (label, a.clone()))
                })
                .collect();
            spectrum_figure(
                &title,
                &format!("amplitude of {} [{}]", channel.name(), channel.unit()),
                &spectra.f_hz,
                series,
                size,
            )
        }
    }
}
