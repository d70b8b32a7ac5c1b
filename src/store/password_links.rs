//! One-time set-password links, kept under the SHA-256 hex of their secret. Creating one
//! replaces a person's unused links; using one sets the password, spends the link and
//! ends the person's page sessions, in one transaction.

use super::ids::PersonId;
use super::people::PERSON_COLUMNS;
use super::{NOW, NOW_PLUS, Person, Store, StoreError, plus};
use sqlx::SqliteConnection;
use std::time::Duration;

/// Stores a link of the person `person_seq` inside a write transaction, in place of their
/// unused ones.
pub(super) async fn insert(
    tx: &mut SqliteConnection,
    hash: &str,
    person_seq: i64,
    lifetime: Duration,
) -> Result<(), StoreError> {
    sqlx::query("delete from password_links where person_seq = ? and used_at is null")
        .bind(person_seq)
        .execute(&mut *tx)
        .await?;
    sqlx::query(&format!(
        "insert into password_links (hash, person_seq, created_at, expires_at) \
         values (?, ?, {NOW}, {NOW_PLUS})"
    ))
    .bind(hash)
    .bind(person_seq)
    .bind(plus(lifetime))
    .execute(&mut *tx)
    .await?;
    Ok(())
}

impl Store {
    /// Stores a set-password link for `person`, valid for `lifetime`; the person's
    /// earlier unused links stop working.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when there is no such person.
    pub async fn create_password_link(
        &self,
        hash: &str,
        person: &PersonId,
        lifetime: Duration,
    ) -> Result<(), StoreError> {
        let mut tx = self.write.begin().await?;
        let person_seq: i64 = sqlx::query_scalar("select seq from people where id = ?")
            .bind(person)
            .fetch_one(&mut *tx)
            .await?;
        insert(&mut tx, hash, person_seq, lifetime).await?;
        tx.commit().await?;
        Ok(())
    }

    /// The person an unused, unexpired link is for (to show whose password is set).
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when the link is unknown, used or expired.
    pub async fn password_link(&self, hash: &str) -> Result<Person, StoreError> {
        Ok(sqlx::query_as(&format!(
            "select {PERSON_COLUMNS} from password_links l join people p on p.seq = l.person_seq \
             where l.hash = ? and l.used_at is null and l.expires_at > {NOW}"
        ))
        .bind(hash)
        .fetch_one(&self.read)
        .await?)
    }

    /// Spends a link: sets the person's password hash (a PHC string), marks the link used
    /// and ends the person's sessions. Returns the person.
    ///
    /// # Errors
    /// [`StoreError::NotFound`] when the link is unknown, used or expired.
    pub async fn consume_password_link(
        &self,
        hash: &str,
        password_hash: &str,
    ) -> Result<PersonId, StoreError> {
        let mut tx = self.write.begin().await?;
        let person_seq: i64 = sqlx::query_scalar(&format!(
            "update password_links set used_at = {NOW} \
             where hash = ? and used_at is null and expires_at > {NOW} returning person_seq"
        ))
        .bind(hash)
        .fetch_one(&mut *tx)
        .await?;
        let person: PersonId =
            sqlx::query_scalar("update people set password_hash = ? where seq = ? returning id")
                .bind(password_hash)
                .bind(person_seq)
                .fetch_one(&mut *tx)
                .await?;
        super::sessions::delete_of(&mut tx, &person).await?;
        tx.commit().await?;
        Ok(person)
    }
}
