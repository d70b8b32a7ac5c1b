//! Statements that run in order inside a write transaction, sent as one query where the
//! backend takes several at once (SQLite: one round trip to its connection's thread, the
//! single writer held for that long), one by one otherwise (PostgreSQL).
//!
//! Each statement decides from the database alone whether it applies (a later one cannot
//! see what an earlier one answered before it runs), and every row any of them returns is
//! handed back, in order.

use super::dialect::{Db, DbConnection, DbRow, SEVERAL_STATEMENTS};
use crate::store::StoreError;
use sqlx::QueryBuilder;

pub(super) struct Statements<'a> {
    /// Written and ended, waiting to be run (always empty on SQLite).
    ended: Vec<QueryBuilder<'a, Db>>,
    current: QueryBuilder<'a, Db>,
}

impl<'a> Statements<'a> {
    /// Begins the first statement with `sql`.
    pub(super) fn new(sql: &str) -> Self {
        Self {
            ended: Vec::new(),
            current: QueryBuilder::new(sql),
        }
    }

    /// The statement being written.
    pub(super) fn current(&mut self) -> &mut QueryBuilder<'a, Db> {
        &mut self.current
    }

    /// Ends the statement being written and begins the next with `sql`.
    pub(super) fn then(&mut self, sql: &str) -> &mut QueryBuilder<'a, Db> {
        if SEVERAL_STATEMENTS {
            self.current.push("; ").push(sql);
        } else {
            let next = QueryBuilder::new(sql);
            self.ended.push(std::mem::replace(&mut self.current, next));
        }
        &mut self.current
    }

    /// Runs them all, in order; the rows they returned.
    pub(super) async fn run(self, conn: &mut DbConnection) -> Result<Vec<DbRow>, StoreError> {
        let mut rows = Vec::new();
        for mut statement in self.ended.into_iter().chain([self.current]) {
            rows.extend(statement.build().fetch_all(&mut *conn).await?);
        }
        Ok(rows)
    }
}
