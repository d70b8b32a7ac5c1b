//! One-time set-password links, kept under the SHA-256 hex of their secret. Creating one
//! replaces a person's unused links; using one sets the password, spends the link and
//! ends the person's page sessions, in one transaction.

use super::Backend;
use super::dialect::*;
use super::people::PERSON_COLUMNS;
use crate::store::ids::PersonId;
use crate::store::{Person, StoreError, plus};
use std::time::Duration;

/// Stores a link of the person `person_seq` inside a write transaction, in place of their
/// unused ones.
pub(super) async fn insert(
    tx: &mut DbConnection,
    hash: &str,
    person_seq: i64,
    lifetime: Duration,
) -> Result<(), StoreError> {
    query("delete from password_links where person_seq = ? and used_at is null")
        .bind(person_seq)
        .execute(&mut *tx)
        .await?;
    query(&format!(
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

impl Backend {
    pub async fn create_password_link(
        &self,
        hash: &str,
        person: &PersonId,
        lifetime: Duration,
    ) -> Result<(), StoreError> {
        let mut tx = self.write.begin().await?;
        let person_seq: i64 = query_scalar("select seq from people where id = ?")
            .bind(person)
            .fetch_one(&mut *tx)
            .await?;
        insert(&mut tx, hash, person_seq, lifetime).await?;
        tx.commit().await?;
        Ok(())
    }

    pub async fn password_link(&self, hash: &str) -> Result<Person, StoreError> {
        Ok(query_as(&format!(
            "select {PERSON_COLUMNS} from password_links l join people p on p.seq = l.person_seq \
             where l.hash = ? and l.used_at is null and l.expires_at > {NOW}"
        ))
        .bind(hash)
        .fetch_one(&self.read)
        .await?)
    }

    pub async fn consume_password_link(
        &self,
        hash: &str,
        password_hash: &str,
    ) -> Result<PersonId, StoreError> {
        let mut tx = self.write.begin().await?;
        let person_seq: i64 = query_scalar(&format!(
            "update password_links set used_at = {NOW} \
             where hash = ? and used_at is null and expires_at > {NOW} returning person_seq"
        ))
        .bind(hash)
        .fetch_one(&mut *tx)
        .await?;
        let person: PersonId =
            query_scalar("update people set password_hash = ? where seq = ? returning id")
                .bind(password_hash)
                .bind(person_seq)
                .fetch_one(&mut *tx)
                .await?;
        super::sessions::delete_of(&mut tx, &person).await?;
        tx.commit().await?;
        Ok(person)
    }
}
