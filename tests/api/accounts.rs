//! The class database's queries on a real SQLite file (or, with
//! `QUARTERCAR_TEST_BACKEND=postgres`, a PostgreSQL database): tokens, sessions,
//! set-password links, rosters, memberships and the hand-over of personal-mode runs.

use quartercar::access::{Role, Scopes};
use quartercar::auth::{ApiToken, Secret};
use quartercar::store::{
    Course, NewCourse, NewMember, NewToken, Store, StoreError, TokenCheck, TokenHolder, TokenOwner,
};
use std::time::Duration;

const WEEK: Duration = Duration::from_secs(7 * 24 * 3600);

pub struct Class {
    pub store: Store,
    pub course: Course,
    /// The SQLite path or PostgreSQL URL.
    pub database: String,
    _dir: tempfile::TempDir,
}

pub async fn class() -> Class {
    let dir = tempfile::tempdir().unwrap();
    let database = if crate::postgres::selected() {
        crate::postgres::fresh_database().await
    } else {
        dir.path().join("class.db").display().to_string()
    };
    let store = Store::open(&database).await.unwrap();
    let course = store
        .create_course(&NewCourse {
            code: "MECH-4410",
            title: "Vehicle dynamics",
            term: Some("2025 spring"),
            term_ends_at: Some("2099-06-30T23:59:59Z"),
        })
        .await
        .unwrap();
    Class {
        store,
        course,
        database,
        _dir: dir,
    }
}

fn member<'a>(
    username: &'a str,
    role: Role,
    team: Option<&'a str>,
    hash: &'a str,
) -> NewMember<'a> {
    NewMember {
        username,
        display_name: username,
        role,
        team,
        link_hash: hash,
        link_lifetime: WEEK,
    }
}

/// Runs raw SQL on the database, to age rows past their expiry.
async fn exec(class: &Class, sql: &str) {
    crate::helpers::raw_rows::<(i64,)>(&class.database, sql).await;
}

#[tokio::test]
async fn a_token_authenticates_until_revoked_or_expired_and_is_touched_once_a_minute() {
    let class = class().await;
    let store = &class.store;
    assert!(!store.has_accounts().await.unwrap());
    let ana = store.create_person("Ana", "Ana P.").await.unwrap();
    assert!(store.has_accounts().await.unwrap());
    let token = ApiToken::generate();
    let info = store
        .create_token(&NewToken {
            name: "laptop",
            lookup: token.lookup(),
            hash: &token.sha256_hex(),
            owner: TokenOwner::Person(ana.id.clone()),
            course: Some(&class.course.id),
            scopes: Scopes::RUNS,
            expires_at: None,
            created_by: None,
        })
        .await
        .unwrap();
    assert_eq!(info.expires_at.as_deref(), Some("2099-06-30T23:59:59.000Z"));
    assert_eq!(info.last_used_at, None);

    let parsed = ApiToken::parse(token.expose_secret()).unwrap();
    let grant = store
        .authenticate_token(parsed.lookup(), &parsed.sha256_hex())
        .await
        .unwrap()
        .grant()
        .expect("valid");
    assert_eq!(grant.scopes, Scopes::RUNS);
    assert_eq!(grant.course.as_ref(), Some(&class.course.id));
    assert!(matches!(&grant.holder, TokenHolder::Person { id, .. } if *id == ana.id));
    assert!(
        store.touch_token(&grant).await.unwrap(),
        "first use is written"
    );
    let again = store
        .authenticate_token(parsed.lookup(), &parsed.sha256_hex())
        .await
        .unwrap()
        .grant()
        .unwrap();
    assert!(
        !store.touch_token(&again).await.unwrap(),
        "within a minute: no write"
    );
    assert!(
        store
            .get_token(&info.id)
            .await
            .unwrap()
            .last_used_at
            .is_some()
    );

    let other = ApiToken::generate();
    assert_eq!(
        store
            .authenticate_token(parsed.lookup(), &other.sha256_hex())
            .await
            .unwrap(),
        TokenCheck::Unknown
    );
    assert_eq!(
        store
            .authenticate_token(other.lookup(), &other.sha256_hex())
            .await
            .unwrap(),
        TokenCheck::Unknown
    );

    exec(
        &class,
        "update api_tokens set expires_at = '2000-01-01T00:00:00.000Z'",
    )
    .await;
    assert!(matches!(
        store
            .authenticate_token(parsed.lookup(), &parsed.sha256_hex())
            .await
            .unwrap(),
        TokenCheck::Expired { .. }
    ));
    exec(&class, "update api_tokens set expires_at = null").await;
    let revoked = store.revoke_token(&info.id).await.unwrap();
    assert!(revoked.revoked_at.is_some());
    assert!(matches!(
        store
            .authenticate_token(parsed.lookup(), &parsed.sha256_hex())
            .await
            .unwrap(),
        TokenCheck::Revoked { .. }
    ));
    let listed = store.list_tokens(Some(&class.course.id)).await.unwrap();
    assert_eq!(listed.len(), 1);
    assert_eq!(listed[0].lookup, token.lookup());
}

#[tokio::test]
async fn sessions_end_when_idle_or_past_their_expiry_and_purge_removes_them() {
    let class = class().await;
    let store = &class.store;
    let ana = store.create_person("ana", "Ana").await.unwrap();
    let hour = Duration::from_secs(3600);
    let (a, b, c) = (Secret::generate(), Secret::generate(), Secret::generate());
    for s in [&a, &b, &c] {
        store
            .create_session(&s.sha256_hex(), &ana.id, hour * 24)
            .await
            .unwrap();
    }
    let live = store
        .session(&a.sha256_hex(), hour)
        .await
        .unwrap()
        .expect("live");
    assert_eq!(live.person, ana.id);
    assert_eq!(
        store
            .session(&Secret::generate().sha256_hex(), hour)
            .await
            .unwrap(),
        None
    );

    let idle_hash = b.sha256_hex();
    exec(&class, &format!(
        "update sessions set last_seen_at = '2000-01-01T00:00:00.000Z' where hash = '{idle_hash}'"
    ))
    .await;
    assert_eq!(store.session(&idle_hash, hour).await.unwrap(), None, "idle");
    let old_hash = c.sha256_hex();
    exec(
        &class,
        &format!(
            "update sessions set expires_at = '2000-01-01T00:00:00.000Z' where hash = '{old_hash}'"
        ),
    )
    .await;
    assert_eq!(
        store.session(&old_hash, hour).await.unwrap(),
        None,
        "expired"
    );
    assert_eq!(store.purge_sessions(hour).await.unwrap(), 2);
    assert!(
        store
            .session(&a.sha256_hex(), hour)
            .await
            .unwrap()
            .is_some()
    );
    assert_eq!(store.delete_sessions_of(&ana.id).await.unwrap(), 1);
}

#[tokio::test]
async fn a_password_link_works_once_and_ends_the_sessions() {
    let class = class().await;
    let store = &class.store;
    let link = Secret::generate();
    let added = store
        .add_members(
            &class.course.id,
            &[member("ana", Role::Student, Some("A"), &link.sha256_hex())],
        )
        .await
        .unwrap();
    let ana = &added[0].0;
    assert!(added[0].1 && !ana.has_password);
    let session = Secret::generate();
    store
        .create_session(&session.sha256_hex(), &ana.id, WEEK)
        .await
        .unwrap();
    assert_eq!(
        store.password_link(&link.sha256_hex()).await.unwrap().id,
        ana.id
    );
    let phc = quartercar::auth::hash_password("a long password").unwrap();
    assert_eq!(
        store
            .consume_password_link(&link.sha256_hex(), &phc)
            .await
            .unwrap(),
        ana.id
    );
    assert!(matches!(
        store.consume_password_link(&link.sha256_hex(), &phc).await,
        Err(StoreError::NotFound)
    ));
    assert_eq!(
        store.session(&session.sha256_hex(), WEEK).await.unwrap(),
        None
    );
    let (person, hash) = store.login_credentials("ANA").await.unwrap();
    assert!(person.has_password);
    assert_eq!(hash.as_deref(), Some(phc.as_str()));

    let expired = Secret::generate();
    store
        .create_password_link(&expired.sha256_hex(), &ana.id, WEEK)
        .await
        .unwrap();
    exec(
        &class,
        "update password_links set expires_at = '2000-01-01T00:00:00.000Z'",
    )
    .await;
    assert!(matches!(
        store
            .consume_password_link(&expired.sha256_hex(), &phc)
            .await,
        Err(StoreError::NotFound)
    ));
}

#[tokio::test]
async fn members_are_added_all_or_none_and_memberships_name_every_course() {
    let class = class().await;
    let store = &class.store;
    let h = Secret::generate().sha256_hex();
    store
        .add_members(&class.course.id, &[member("bo", Role::Ta, None, &h)])
        .await
        .unwrap();
    let refused = store
        .add_members(
            &class.course.id,
            &[
                member(
                    "ana",
                    Role::Student,
                    Some("A"),
                    &Secret::generate().sha256_hex(),
                ),
                member(
                    "BO",
                    Role::Student,
                    Some("A"),
                    &Secret::generate().sha256_hex(),
                ),
            ],
        )
        .await;
    assert!(
        matches!(refused, Err(StoreError::Conflict(ref what)) if what.contains("BO")),
        "{refused:?}"
    );
    assert!(
        store.person_by_username("ana").await.is_err(),
        "nothing of the batch stays"
    );
    assert!(store.list_teams(&class.course.id).await.unwrap().is_empty());

    let other = store
        .create_course(&NewCourse {
            code: "MECH-5000",
            title: "Advanced",
            term: None,
            term_ends_at: None,
        })
        .await
        .unwrap();
    let bo = store.person_by_username("bo").await.unwrap();
    let team = store.create_team(&other.id, "B").await.unwrap();
    store
        .enroll(&bo.id, &other.id, Role::Student, Some(&team.id))
        .await
        .unwrap();
    assert!(matches!(
        store.enroll(&bo.id, &other.id, Role::Student, None).await,
        Err(StoreError::Conflict(_))
    ));
    store.set_site_admin(&bo.id, true).await.unwrap();
    let m = store.membership_of(&bo.id).await.unwrap();
    assert!(m.site_admin);
    let roles: Vec<_> = m
        .courses
        .iter()
        .map(|c| (c.course_code.as_str(), c.role, c.team.clone()))
        .collect();
    assert_eq!(
        roles,
        [
            ("MECH-4410", Role::Ta, None),
            ("MECH-5000", Role::Student, Some(team.id.clone()))
        ]
    );
    store
        .change_role(&bo.id, &other.id, Role::Instructor, None)
        .await
        .unwrap();
    store.unenroll(&bo.id, &class.course.id).await.unwrap();
    let m = store.membership_of(&bo.id).await.unwrap();
    assert_eq!(m.courses.len(), 1);
    assert_eq!(m.courses[0].role, Role::Instructor);
    assert_eq!(
        store.roster(&other.id).await.unwrap()[0].role,
        Role::Instructor
    );
}

#[tokio::test]
async fn assign_runs_moves_only_runs_and_jobs_without_a_course() {
    let class = class().await;
    let store = &class.store;
    let ana = store.create_person("ana", "Ana").await.unwrap();
    let team = store.create_team(&class.course.id, "A").await.unwrap();
    let other = store.create_team(&class.course.id, "B").await.unwrap();
    for (id, course) in [("r1", "null"), ("r2", "null"), ("r3", "1")] {
        exec(
            &class,
            &format!(
                "insert into runs (id, kind, name, status, created_at, course_seq, team_seq) \
             values ('{id}', 'simulation', '{id}', 'succeeded', '2024-01-01T00:00:00.000Z', \
             {course}, (select seq from teams where name = 'B' and {course} is not null))"
            ),
        )
        .await;
    }
    exec(
        &class,
        "insert into jobs (id, kind, run_seq, status, spec, created_at) \
        values ('j1', 'simulation', (select seq from runs where id = 'r1'), 'succeeded', '{}', \
        '2024-01-01T00:00:00.000Z')",
    )
    .await;
    let moved = store
        .assign_runs(&class.course.id, &team.id, &ana.id)
        .await
        .unwrap();
    assert_eq!(moved, (2, 1));
    assert_eq!(
        store
            .assign_runs(&class.course.id, &team.id, &ana.id)
            .await
            .unwrap(),
        (0, 0)
    );
    let teams: Vec<(String, String)> = crate::helpers::raw_rows(
        &class.database,
        "select r.id, t.name from runs r join teams t on t.seq = r.team_seq order by r.id",
    )
    .await;
    assert_eq!(
        teams,
        [
            ("r1".into(), "A".into()),
            ("r2".into(), "A".into()),
            ("r3".into(), other.name.clone())
        ]
    );
}
