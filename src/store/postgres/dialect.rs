//! What the shared queries of `sql/` need from PostgreSQL: its types, the statement
//! builders and the few SQL fragments that differ from SQLite's.
//!
//! The queries write SQLite's `?` placeholders; PostgreSQL numbers its own (`$1`, `$2`,
//! …). [`numbered`] rewrites a statement's text once and keeps the result, so a statement
//! is rewritten on its first use only. The texts are a fixed set (constants and the
//! fragments they are built from; statements with lists of values are built with
//! `QueryBuilder`, which writes `$N` itself), so the kept texts do not grow without bound.

use sqlx::FromRow;
use sqlx::query::{Query, QueryAs, QueryScalar};
use std::collections::HashMap;
use std::sync::{LazyLock, RwLock};

pub type Db = sqlx::Postgres;
pub type DbRow = sqlx::postgres::PgRow;
pub type DbConnection = sqlx::PgConnection;
type Args<'q> = <Db as sqlx::Database>::Arguments<'q>;

/// A statement of `sql`.
pub fn query<'q>(sql: &str) -> Query<'q, Db, Args<'q>> {
    sqlx::query(numbered(sql))
}

/// A statement of `sql` whose rows are `O`.
pub fn query_as<'q, O>(sql: &str) -> QueryAs<'q, Db, O, Args<'q>>
where
    O: for<'r> FromRow<'r, DbRow>,
{
    sqlx::query_as(numbered(sql))
}

/// A statement of `sql` whose rows are one `O` each.
pub fn query_scalar<'q, O>(sql: &str) -> QueryScalar<'q, Db, O, Args<'q>>
where
    (O,): for<'r> FromRow<'r, DbRow>,
{
    sqlx::query_scalar(numbered(sql))
}

/// `sql` with its `?` placeholders numbered `$1`, `$2`, … (none inside quotes), rewritten
/// once per distinct text.
pub fn numbered(sql: &str) -> &'static str {
    static DONE: LazyLock<RwLock<HashMap<String, &'static str>>> = LazyLock::new(Default::default);
    if let Some(done) = DONE.read().unwrap_or_else(|e| e.into_inner()).get(sql) {
        return done;
    }
    let rewritten: &'static str = Box::leak(number_placeholders(sql).into_boxed_str());
    DONE.write()
        .unwrap_or_else(|e| e.into_inner())
        .entry(sql.to_owned())
        .or_insert(rewritten)
}

/// `sql` with each `?` outside single or double quotes replaced by `$N`, counting from 1.
fn number_placeholders(sql: &str) -> String {
    let mut out = String::with_capacity(sql.len() + 16);
    let mut quote: Option<char> = None;
    let mut n = 0;
    for c in sql.chars() {
        match (quote, c) {
            (None, '\'' | '"') => quote = Some(c),
            (Some(q), _) if c == q => quote = None,
            (None, '?') => {
                n += 1;
                out.push('$');
                out.push_str(&n.to_string());
                continue;
            }
            _ => {}
        }
        out.push(c);
    }
    out
}

/// The current time as RFC 3339 UTC with milliseconds, as the store writes times (the
/// session's time zone is UTC).
pub const NOW: &str = "to_char(statement_timestamp(), 'YYYY-MM-DD\"T\"HH24:MI:SS.MS\"Z\"')";

/// The current time moved by the interval bound in place of its `?` (`'+3600 seconds'`,
/// see [`crate::store::plus`]), in the format of [`NOW`].
pub const NOW_PLUS: &str = "to_char(statement_timestamp() + cast(? as interval), \
    'YYYY-MM-DD\"T\"HH24:MI:SS.MS\"Z\"')";

/// Whether several processes share the database: yes.
pub const SHARED: bool = true;

/// Tells every process listening on `channel` of a queue event, when the transaction on
/// `conn` commits (PostgreSQL's `NOTIFY`).
pub async fn notify(
    conn: &mut DbConnection,
    channel: &str,
    payload: &str,
) -> Result<(), sqlx::Error> {
    query("select pg_notify(?, ?)")
        .bind(channel)
        .bind(payload)
        .execute(conn)
        .await?;
    Ok(())
}

/// The key of the transaction-level advisory lock that queues take (`qc_queue`).
const QUEUE_LOCK: i64 = 0x7163_5f71_7565_7565;

/// Makes the queue's capacity check and the insert that follows it one step for every
/// process: the transaction on `conn` holds the queue's advisory lock until it ends, and
/// the next one to queue waits for it (so counts the job it committed).
pub async fn lock_queue(conn: &mut DbConnection) -> Result<(), sqlx::Error> {
    query("select pg_advisory_xact_lock(?)")
        .bind(QUEUE_LOCK)
        .execute(conn)
        .await?;
    Ok(())
}

/// Whether one query may hold several statements: no, a prepared statement is one statement.
pub const SEVERAL_STATEMENTS: bool = false;

/// The claim's row lock: concurrent claims skip a job another one is taking.
pub const SKIP_LOCKED: &str = " for update skip locked";

/// A row lock held until the transaction ends: a claim, completion or other change of
/// the row waits for it (and this statement for theirs).
pub const FOR_UPDATE: &str = " for update";

/// Case-insensitive `LIKE`.
pub const LIKE: &str = "ilike";

/// The number at key `name` of a run's `params` document.
pub fn param_number(name: &str) -> String {
    format!("cast(cast(r.params as jsonb) ->> '{name}' as double precision)")
}

/// The JSON object of a run's tags (`run_tags t`), `null` for none.
macro_rules! tags_object {
    () => {
        "json_object_agg(t.key, t.value)"
    };
}

/// The store's tables in the current schema (the migrations' bookkeeping left out).
pub const TABLES: &str = "select cast(table_name as text) from information_schema.tables \
    where table_schema = current_schema() and table_type = 'BASE TABLE' \
    and table_name <> '_sqlx_migrations' order by 1";

/// The columns of the table bound to `?`, in order: `(name, data type, 'YES' for an
/// identity column)`.
pub const COLUMNS: &str = "select cast(column_name as text), cast(data_type as text), \
    cast(is_identity as text) from information_schema.columns \
    where table_schema = current_schema() and cast(table_name as text) = ? \
    order by ordinal_position";

/// The tables the foreign keys of the table bound to `?` reference.
pub const REFERENCES: &str = "select distinct cast(p.relname as text) from pg_constraint c \
    join pg_class t on t.oid = c.conrelid join pg_class p on p.oid = c.confrelid \
    join pg_namespace n on n.oid = t.relnamespace \
    where c.contype = 'f' and n.nspname = current_schema() and cast(t.relname as text) = ?";

/// The statement that makes the identity `column` of `table` continue after the largest
/// value a copy wrote.
pub fn continue_generated(table: &str, column: &str) -> String {
    format!(
        "select setval(pg_get_serial_sequence('\"{table}\"', '{column}'), \
         coalesce(max(\"{column}\"), 0) + 1, false) from \"{table}\""
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn placeholders_are_numbered_outside_quotes() {
        assert_eq!(
            number_placeholders("select '?', \"a?\" from t where a = ? and b in (?, ?)"),
            "select '?', \"a?\" from t where a = $1 and b in ($2, $3)"
        );
        let first = numbered("select ? + ?");
        assert_eq!(first, "select $1 + $2");
        assert!(std::ptr::eq(first, numbered("select ? + ?")));
    }
}
