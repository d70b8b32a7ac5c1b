//! What the shared queries of `sql/` need from SQLite: its types, the statement builders
//! (placeholders are `?`, as the queries write them) and the few SQL fragments that differ
//! from PostgreSQL's.

use sqlx::FromRow;
use sqlx::query::{Query, QueryAs, QueryScalar};

pub type Db = sqlx::Sqlite;
pub type DbRow = sqlx::sqlite::SqliteRow;
pub type DbConnection = sqlx::SqliteConnection;
type Args<'q> = <Db as sqlx::Database>::Arguments<'q>;

/// A statement of `sql`.
pub fn query(sql: &str) -> Query<'_, Db, Args<'_>> {
    sqlx::query(sql)
}

/// A statement of `sql` whose rows are `O`.
pub fn query_as<O>(sql: &str) -> QueryAs<'_, Db, O, Args<'_>>
where
    O: for<'r> FromRow<'r, DbRow>,
{
    sqlx::query_as(sql)
}

/// A statement of `sql` whose rows are one `O` each.
pub fn query_scalar<O>(sql: &str) -> QueryScalar<'_, Db, O, Args<'_>>
where
    (O,): for<'r> FromRow<'r, DbRow>,
{
    sqlx::query_scalar(sql)
}

/// The current time as RFC 3339 UTC with milliseconds, as the store writes times.
pub const NOW: &str = "strftime('%Y-%m-%dT%H:%M:%fZ', 'now')";

/// The current time moved by the interval bound in place of its `?` (`'+3600 seconds'`,
/// see [`crate::store::plus`]), in the format of [`NOW`].
pub const NOW_PLUS: &str = "strftime('%Y-%m-%dT%H:%M:%fZ', 'now', ?)";

/// Whether several processes share the database: no, a SQLite file has one writing process.
pub const SHARED: bool = false;

/// Tells other processes of a queue event on `channel`: nobody to tell (see [`SHARED`]).
pub async fn notify(
    _conn: &mut DbConnection,
    _channel: &str,
    _payload: &str,
) -> Result<(), sqlx::Error> {
    Ok(())
}

/// Makes the queue's capacity check and its insert one step: they are already, inside
/// the single writer's transaction.
pub async fn lock_queue(_conn: &mut DbConnection) -> Result<(), sqlx::Error> {
    Ok(())
}

/// Whether one query may hold several statements: yes, run in order in one round trip to the connection's thread.
pub const SEVERAL_STATEMENTS: bool = true;

/// The claim's row lock: none, the single writer claims one job at a time.
pub const SKIP_LOCKED: &str = "";

/// A row lock held until the transaction ends: none, the single writer is alone.
pub const FOR_UPDATE: &str = "";

/// Case-insensitive `LIKE` (SQLite's is, for ASCII letters).
pub const LIKE: &str = "like";

/// The number at key `name` of a run's `params` document.
pub fn param_number(name: &str) -> String {
    format!("json_extract(r.params, '$.{name}')")
}

/// The JSON object of a run's tags (`run_tags t`), `null` for none.
macro_rules! tags_object {
    () => {
        "json_group_object(t.key, t.value)"
    };
}

/// The store's tables (SQLite's own and the migrations' bookkeeping left out), by name.
pub const TABLES: &str = "select name from sqlite_master where type = 'table' \
    and name not like 'sqlite\\_%' escape '\\' and name <> '_sqlx_migrations' order by name";

/// The columns of the table bound to `?`, in order: `(name, declared type, 'YES' when
/// the database generates its values)`; SQLite's `integer primary key` continues after
/// the largest value by itself, so none is marked.
pub const COLUMNS: &str = "select name, type, 'NO' from pragma_table_info(?) order by cid";

/// The tables the foreign keys of the table bound to `?` reference.
pub const REFERENCES: &str = "select distinct \"table\" from pragma_foreign_key_list(?)";

/// The statement that makes the generated `column` of `table` continue after the values
/// a copy wrote: none is ever marked on SQLite (see [`COLUMNS`]), so it does nothing.
pub fn continue_generated(_table: &str, _column: &str) -> String {
    "select 1".into()
}
