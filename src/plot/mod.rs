//! Publication-quality line and marker plots as SVG (pure), and PNG rasterised from the same SVG.
//!
//! A [`Figure`] has one or more stacked [`Panel`]s sharing a width; each panel has axes
//! labelled with quantity and unit, "nice" 1-2-5 ticks, light grid lines, and a legend.
//! Series use the Okabe–Ito palette, which stays distinguishable for colour-blind readers,
//! with a distinct dash pattern per series as a second cue. All user text is escaped.
//! Output is deterministic: the same figure gives the same bytes.

pub mod class;
pub mod figures;
pub mod png;
pub mod svg;
pub mod ticks;

pub use svg::render_svg;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Style {
    /// A line through the points; with `y_range`, a shaded band behind it.
    #[default]
    Line,
    /// A marker at each point; with `y_range`, a vertical error bar through it.
    Points,
}

/// One line (or set of markers) of a panel.
#[derive(Debug, Clone, Default)]
pub struct Series {
    /// Legend text (user text: escaped when rendered).
    pub label: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub style: Style,
    /// Per point, the low and high end of its band or error bar (empty: none).
    pub y_range: Vec<(f64, f64)>,
}

/// Axis scale.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    Linear,
    Log,
}

/// One set of axes.
#[derive(Debug, Clone)]
pub struct Panel {
    /// Axis label with unit, e.g. `time t [s]`.
    pub x_label: String,
    pub y_label: String,
    pub x_scale: Scale,
    pub y_scale: Scale,
    pub series: Vec<Series>,
    /// Names of the x positions 0, 1, … of a categorical axis (user text; empty: numeric).
    pub x_categories: Vec<String>,
    /// Relative height of this panel in the figure.
    pub weight: f64,
}

/// A whole figure.
#[derive(Debug, Clone)]
pub struct Figure {
    pub title: String,
    /// Size in pixels (SVG user units).
    pub width: u32,
    pub height: u32,
    pub panels: Vec<Panel>,
}

/// Smallest and largest figure sides [px].
pub const SIZE_RANGE: (u32, u32) = (200, 4000);

/// Okabe–Ito colours, in the order series take them (yellow left out: too pale on white).
pub const PALETTE: [&str; 7] = [
    "#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000",
];

/// Dash patterns paired with the colours (solid first).
pub const DASHES: [&str; 7] = ["", "6 3", "2 2", "8 3 2 3", "4 4", "1 3", "10 4"];
