//! Queries on runs, their tags and their sample channels.

use super::ids::CourseId;
use super::kinds::RunKind;
use super::owner::Visibility;

/// Filters of `GET /api/v1/runs`.
#[derive(Debug, Clone, Default)]
pub struct RunFilter {
    pub kind: Option<RunKind>,
    /// Case-insensitive substring of the name.
    pub name: Option<String>,
    /// Every `(key, value)` must match.
    pub tags: Vec<(String, String)>,
    /// Only runs older than this `seq` (the cursor).
    pub before_seq: Option<i64>,
    /// Each `(parameter, min, max)`: the run's parameter lies within the bounds given.
    pub param_ranges: Vec<(&'static str, Option<f64>, Option<f64>)>,
    /// Oldest first instead of newest first (then `before_seq` means "after").
    pub oldest_first: bool,
    pub limit: i64,
    /// Which runs the caller may see.
    pub visibility: Visibility,
    /// Only the runs of this course.
    pub course: Option<CourseId>,
}
