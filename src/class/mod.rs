//! The instructor's class view (pure): statistics of repeated runs, the summary of every
//! team's results against the model, aggregates of repeated runs with their mean aligned
//! trace, and the course tables as CSV.
//!
//! Units are SI throughout (Hz, N/m, N·s/m, N, kg, m, s, rev/min for a cam); a damping
//! ratio and a difference in percent have none. Nothing here reads the database or knows
//! about requests: [`crate::service::class`] turns stored runs into [`ClassRun`]s.

pub mod aggregate;
pub mod stats;
pub mod summary;
pub mod tables;

pub use aggregate::{MeanTrace, RunsAggregate, aggregate_quantities, mean_trace};
pub use stats::Estimate;
pub use summary::{ClassRun, ClassSummary, SummaryRow, summarise};
pub use tables::{COURSE_COLUMNS, course_csv, course_rows, summary_csv};
