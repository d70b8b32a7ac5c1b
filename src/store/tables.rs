//! Tables as plain rows, for copying a whole database between the backends
//! (`quartercar db copy`): the kinds of value a column holds, a row's cells, the plan of
//! which table is copied when (parents before the tables that reference them) and the
//! checksum both ends compute of what they hold.
//!
//! The two schemas hold the same values in slightly different types: SQLite keeps flags
//! as integers 0/1 where PostgreSQL has booleans, and `integer`/`bigint`, `real`/`double
//! precision`, `blob`/`bytea` name the same values. A cell is converted, losslessly or
//! not at all, to the kind of the target's column, and checksums are taken of the
//! canonical form (a boolean as the integer 0 or 1), so that both ends of a copy compute
//! the same sum of the same rows.

use sha2::{Digest, Sha256};
use std::collections::{BTreeMap, BTreeSet};

/// What a column holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Integer,
    Real,
    Text,
    Blob,
    Boolean,
}

impl Kind {
    /// The kind of a column declared with `declared` (SQLite's declared type or
    /// PostgreSQL's `information_schema` data type), `None` for a type the store never
    /// declares.
    #[must_use]
    pub fn of_declared(declared: &str) -> Option<Self> {
        Some(match declared.to_ascii_lowercase().as_str() {
            "integer" | "bigint" | "int" | "int8" => Self::Integer,
            "real" | "double precision" | "float8" => Self::Real,
            "text" => Self::Text,
            "blob" | "bytea" => Self::Blob,
            "boolean" | "bool" => Self::Boolean,
            _ => return None,
        })
    }
}

/// One value of a row.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    Null,
    Integer(i64),
    Real(f64),
    Text(String),
    Blob(Vec<u8>),
    Boolean(bool),
}

/// The largest integer every f64 holds exactly (2⁵³).
const EXACT_INTEGERS: i64 = 1 << 53;

impl Cell {
    /// This value as a column of kind `kind` holds it, when that loses nothing: a flag
    /// passes between 0/1 and a boolean, an integer becomes a real when exact; anything
    /// else must already be of that kind.
    ///
    /// # Errors
    /// A description of the value that does not fit.
    pub fn into_kind(self, kind: Kind) -> Result<Self, String> {
        match (self, kind) {
            (Self::Null, _) => Ok(Self::Null),
            (Self::Integer(i @ (0 | 1)), Kind::Boolean) => Ok(Self::Boolean(i == 1)),
            (Self::Boolean(b), Kind::Integer) => Ok(Self::Integer(i64::from(b))),
            (Self::Integer(i), Kind::Real) if i.abs() <= EXACT_INTEGERS =>
            {
                #[allow(clippy::cast_precision_loss)]
                Ok(Self::Real(i as f64))
            }
            (cell, kind) if cell.kind() == Some(kind) => Ok(cell),
            (cell, kind) => Err(format!(
                "{} does not fit a {kind:?} column",
                cell.describe()
            )),
        }
    }

    fn kind(&self) -> Option<Kind> {
        Some(match self {
            Self::Null => return None,
            Self::Integer(_) => Kind::Integer,
            Self::Real(_) => Kind::Real,
            Self::Text(_) => Kind::Text,
            Self::Blob(_) => Kind::Blob,
            Self::Boolean(_) => Kind::Boolean,
        })
    }

    /// A short description for an error (never a whole document or blob).
    fn describe(&self) -> String {
        match self {
            Self::Text(t) => format!("the text {:?}", t.chars().take(40).collect::<String>()),
            Self::Blob(b) => format!("a blob of {} bytes", b.len()),
            other => format!("{other:?}"),
        }
    }

    /// Feeds the canonical bytes of this value to `hash`: a tag, then the value (a
    /// boolean as the integer it is on SQLite; lengths before texts and blobs).
    fn hash_into(&self, hash: &mut Sha256) {
        match self {
            Self::Null => hash.update([0]),
            Self::Integer(i) => {
                hash.update([1]);
                hash.update(i.to_le_bytes());
            }
            Self::Boolean(b) => {
                hash.update([1]);
                hash.update(i64::from(*b).to_le_bytes());
            }
            Self::Real(x) => {
                hash.update([2]);
                hash.update(x.to_bits().to_le_bytes());
            }
            Self::Text(t) => {
                hash.update([3]);
                hash.update((t.len() as u64).to_le_bytes());
                hash.update(t.as_bytes());
            }
            Self::Blob(b) => {
                hash.update([4]);
                hash.update((b.len() as u64).to_le_bytes());
                hash.update(b);
            }
        }
    }
}

/// A table as one end of a copy declares it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TableShape {
    pub name: String,
    /// `(name, kind)` in the table's order.
    pub columns: Vec<(String, Kind)>,
    /// The column whose values the database generates (PostgreSQL's identity columns),
    /// whose generator must continue after the copied values.
    pub generated: Option<String>,
    /// The tables this one's foreign keys reference.
    pub parents: BTreeSet<String>,
}

/// How one table is copied: its columns in the order both ends read and write them,
/// with the kind each end declares.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TablePlan {
    pub name: String,
    /// `(column, kind at the source, kind at the target)`.
    pub columns: Vec<(String, Kind, Kind)>,
    /// The target's generated column, if any.
    pub generated: Option<String>,
}

impl TablePlan {
    /// The column list, for `select … from` and `insert into … (…)`.
    #[must_use]
    pub fn column_list(&self) -> String {
        self.columns
            .iter()
            .map(|(c, _, _)| format!("\"{c}\""))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// The tables to copy, each after the tables it references, with the columns both ends
/// have.
///
/// # Errors
/// When the two schemas differ (a table or column only one end has: the two binaries'
/// migrations disagree) or the references form a cycle.
pub fn plan(source: &[TableShape], target: &[TableShape]) -> Result<Vec<TablePlan>, String> {
    let targets: BTreeMap<&str, &TableShape> =
        target.iter().map(|t| (t.name.as_str(), t)).collect();
    let sources: BTreeMap<&str, &TableShape> =
        source.iter().map(|t| (t.name.as_str(), t)).collect();
    if let Some(only) = targets.keys().find(|n| !sources.contains_key(*n)) {
        return Err(format!("table {only} exists in the target only"));
    }
    let mut plans = BTreeMap::new();
    for (name, s) in &sources {
        let t = targets
            .get(name)
            .ok_or_else(|| format!("table {name} exists in the source only"))?;
        let target_kinds: BTreeMap<&str, Kind> =
            t.columns.iter().map(|(c, k)| (c.as_str(), *k)).collect();
        if let Some((c, _)) = t
            .columns
            .iter()
            .find(|(c, _)| !s.columns.iter().any(|(sc, _)| sc == c))
        {
            return Err(format!("column {name}.{c} exists in the target only"));
        }
        let columns = s
            .columns
            .iter()
            .map(|(c, k)| {
                target_kinds
                    .get(c.as_str())
                    .map(|tk| (c.clone(), *k, *tk))
                    .ok_or_else(|| format!("column {name}.{c} exists in the source only"))
            })
            .collect::<Result<Vec<_>, _>>()?;
        plans.insert(
            *name,
            TablePlan {
                name: (*name).to_owned(),
                columns,
                generated: t.generated.clone(),
            },
        );
    }
    // Parents first (Kahn's algorithm; ties by name, so the order is stable).
    let mut done: Vec<TablePlan> = Vec::with_capacity(plans.len());
    let mut placed = BTreeSet::new();
    while !plans.is_empty() {
        let ready: Vec<&str> = plans
            .keys()
            .copied()
            .filter(|n| {
                sources[n]
                    .parents
                    .iter()
                    .all(|p| p == n || placed.contains(p.as_str()))
            })
            .collect();
        if ready.is_empty() {
            let left: Vec<&str> = plans.keys().copied().collect();
            return Err(format!(
                "the references of {} form a cycle",
                left.join(", ")
            ));
        }
        for n in ready {
            placed.insert(n);
            done.extend(plans.remove(n));
        }
    }
    Ok(done)
}

/// A table's row count and checksum: SHA-256 of its rows' SHA-256 digests in sorted
/// order, so that it does not depend on the order either end returns rows in.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct TableSum {
    rows: Vec<[u8; 32]>,
}

impl TableSum {
    /// Adds a row of `cells` (in the plan's column order).
    pub fn add(&mut self, cells: &[Cell]) {
        let mut hash = Sha256::new();
        for cell in cells {
            cell.hash_into(&mut hash);
        }
        self.rows.push(hash.finalize().into());
    }

    /// The checksum, as lowercase hex.
    #[must_use]
    pub fn finish(mut self) -> Checksum {
        self.rows.sort_unstable();
        let mut hash = Sha256::new();
        for row in &self.rows {
            hash.update(row);
        }
        Checksum {
            rows: self.rows.len(),
            sha256: format!("{:x}", hash.finalize()),
        }
    }
}

/// What [`TableSum::finish`] gives: a row count and a checksum both ends can compare.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Checksum {
    pub rows: usize,
    pub sha256: String,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shape(name: &str, columns: &[(&str, Kind)], parents: &[&str]) -> TableShape {
        TableShape {
            name: name.into(),
            columns: columns.iter().map(|(c, k)| ((*c).into(), *k)).collect(),
            generated: None,
            parents: parents.iter().map(|p| (*p).into()).collect(),
        }
    }

    #[test]
    fn parents_come_before_the_tables_that_reference_them() {
        let tables = [
            shape("tags", &[("run_seq", Kind::Integer)], &["runs"]),
            shape("runs", &[("seq", Kind::Integer)], &["courses", "runs"]),
            shape("courses", &[("seq", Kind::Integer)], &[]),
            shape("audit", &[("seq", Kind::Integer)], &["courses"]),
        ];
        let order: Vec<String> = plan(&tables, &tables)
            .unwrap()
            .into_iter()
            .map(|p| p.name)
            .collect();
        assert_eq!(order, ["courses", "audit", "runs", "tags"]);
    }

    #[test]
    fn a_reference_cycle_and_differing_schemas_are_refused() {
        let cycle = [shape("a", &[], &["b"]), shape("b", &[], &["a"])];
        assert!(plan(&cycle, &cycle).unwrap_err().contains("cycle"));
        let source = [shape(
            "runs",
            &[("seq", Kind::Integer), ("x", Kind::Text)],
            &[],
        )];
        let target = [shape("runs", &[("seq", Kind::Integer)], &[])];
        assert!(plan(&source, &target).unwrap_err().contains("runs.x"));
        assert!(plan(&target, &source).unwrap_err().contains("runs.x"));
        assert!(plan(&source, &[]).unwrap_err().contains("source only"));
    }

    #[test]
    fn columns_are_matched_by_name_whatever_their_order() {
        let source = [shape("t", &[("a", Kind::Integer), ("b", Kind::Text)], &[])];
        let target = [shape("t", &[("b", Kind::Text), ("a", Kind::Boolean)], &[])];
        let p = &plan(&source, &target).unwrap()[0];
        assert_eq!(
            p.columns,
            [
                ("a".into(), Kind::Integer, Kind::Boolean),
                ("b".into(), Kind::Text, Kind::Text)
            ]
        );
        assert_eq!(p.column_list(), "\"a\", \"b\"");
    }

    #[test]
    fn flags_pass_between_integers_and_booleans_and_nothing_is_lost_silently() {
        assert_eq!(
            Cell::Integer(1).into_kind(Kind::Boolean),
            Ok(Cell::Boolean(true))
        );
        assert_eq!(
            Cell::Boolean(false).into_kind(Kind::Integer),
            Ok(Cell::Integer(0))
        );
        assert_eq!(Cell::Integer(3).into_kind(Kind::Real), Ok(Cell::Real(3.0)));
        assert_eq!(Cell::Null.into_kind(Kind::Blob), Ok(Cell::Null));
        assert!(Cell::Integer(2).into_kind(Kind::Boolean).is_err());
        assert!(Cell::Real(0.5).into_kind(Kind::Integer).is_err());
        assert!(Cell::Integer(1 << 60).into_kind(Kind::Real).is_err());
        assert!(Cell::Text("1".into()).into_kind(Kind::Integer).is_err());
    }

    #[test]
    fn the_checksum_ignores_row_order_and_booleans_sum_as_their_integers() {
        let rows = [
            vec![
                Cell::Integer(1),
                Cell::Text("a".into()),
                Cell::Boolean(true),
            ],
            vec![Cell::Integer(2), Cell::Null, Cell::Boolean(false)],
        ];
        let mut forward = TableSum::default();
        let mut backward = TableSum::default();
        for r in &rows {
            forward.add(r);
        }
        for r in rows.iter().rev() {
            backward.add(r);
        }
        assert_eq!(forward.clone().finish(), backward.finish());
        assert_eq!(forward.clone().finish().rows, 2);
        let mut sqlite_flags = TableSum::default();
        sqlite_flags.add(&[Cell::Integer(1), Cell::Text("a".into()), Cell::Integer(1)]);
        sqlite_flags.add(&[Cell::Integer(2), Cell::Null, Cell::Integer(0)]);
        assert_eq!(forward.clone().finish(), sqlite_flags.finish());
        // Any change of a value changes the sum; so does a null where an empty text was.
        let mut changed = TableSum::default();
        changed.add(&[
            Cell::Integer(1),
            Cell::Text(String::new()),
            Cell::Boolean(true),
        ]);
        changed.add(&[Cell::Integer(2), Cell::Null, Cell::Boolean(false)]);
        assert_ne!(forward.finish(), changed.finish());
    }
}
