//! Statements that run in order inside a write transaction, sent as one query where the
//! backend takes several at once (SQLite: one round trip to its connection's thread, the
//! single writer held for that long), one by one otherwise (PostgreSQL).
//!
//! Each statement decides from the database alone whether it applies (a later one cannot
//! see what an earlier one answered before it runs), and every row any of them returns is
//! handed back, in order.

use super::dialect::{Db, DbConnection, DbRow, SEVERAL_STATEMENTS};
use crate::store::StoreError;
use sqlx::{QueryBuilder, Row};

pub(super) struct Statements<'a> {
    /// Written and ended, waiting to be run (always empty on SQLite).
    ended: Vec<QueryBuilder<'a, Db>>,
    /// The statement being written (on SQLite, all of them), if one was begun.
    current: Option<QueryBuilder<'a, Db>>,
}

impl<'a> Statements<'a> {
    /// None yet.
    pub(super) fn new() -> Self {
        Self {
            ended: Vec::new(),
            current: None,
        }
    }

    /// Ends the statement being written, if any, and begins the next with `sql`.
    pub(super) fn then(&mut self, sql: &str) -> &mut QueryBuilder<'a, Db> {
        let next = match self.current.take() {
            Some(mut current) if SEVERAL_STATEMENTS => {
                current.push("; ").push(sql);
                current
            }
            Some(current) => {
                self.ended.push(current);
                QueryBuilder::new(sql)
            }
            None => QueryBuilder::new(sql),
        };
        self.current.insert(next)
    }

    /// Runs them all, in order; the rows they returned.
    pub(super) async fn run(self, conn: &mut DbConnection) -> Result<Vec<DbRow>, StoreError> {
        let mut rows = Vec::new();
        for mut statement in self.ended.into_iter().chain(self.current) {
            rows.extend(statement.build().fetch_all(&mut *conn).await?);
        }
        Ok(rows)
    }
}

/// The rows among `rows` whose columns include `column`: those of the statement that
/// alone returns a column of that name.
pub(super) fn returned_by<'r>(rows: &'r [DbRow], column: &str) -> impl Iterator<Item = &'r DbRow> {
    rows.iter().filter(move |row| row.try_column(column).is_ok())
}
