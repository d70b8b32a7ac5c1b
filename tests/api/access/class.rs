//! A class for the access tests: two courses, teams A and B in the first, a person of
//! every role with their API tokens, a team A bench token, and credentials that must be
//! refused (malformed, unknown, expired, revoked). Runs of team A, team B and the staff
//! are stored through the API by their authors.

use crate::helpers::TestApp;
use quartercar::access::{Role, Scopes};
use quartercar::auth::ApiToken;
use quartercar::store::{CourseId, NewCourse, NewToken, PersonId, Store, TeamId, TokenOwner};
use serde_json::{Value, json};
use std::collections::BTreeMap;

/// Every kind of caller the route × caller matrix tries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Caller {
    Nobody,
    Malformed,
    Unknown,
    Expired,
    Revoked,
    StudentA,
    StudentB,
    Ta,
    Instructor,
    OtherInstructor,
    SiteAdmin,
    BenchA,
}

impl Caller {
    pub const ALL: [Self; 12] = [
        Self::Nobody,
        Self::Malformed,
        Self::Unknown,
        Self::Expired,
        Self::Revoked,
        Self::StudentA,
        Self::StudentB,
        Self::Ta,
        Self::Instructor,
        Self::OtherInstructor,
        Self::SiteAdmin,
        Self::BenchA,
    ];

    /// Whether the caller carries no credential the server accepts.
    pub fn is_refused(self) -> bool {
        matches!(
            self,
            Self::Nobody | Self::Malformed | Self::Unknown | Self::Expired | Self::Revoked
        )
    }
}

pub struct Class {
    pub course: CourseId,
    pub other_course: CourseId,
    pub team_a: TeamId,
    pub team_b: TeamId,
    /// The `Authorization` value of each caller (none for `Nobody`).
    pub auth: BTreeMap<Caller, String>,
    pub people: BTreeMap<Caller, PersonId>,
}

pub(crate) async fn token(
    store: &Store,
    name: &str,
    owner: TokenOwner,
    course: &CourseId,
    scopes: Scopes,
    expires: Option<&str>,
) -> String {
    let token = ApiToken::generate();
    let hash = token.sha256_hex();
    store
        .create_token(&NewToken {
            name,
            lookup: token.lookup(),
            hash: &hash,
            owner,
            course: Some(course),
            scopes,
            expires_at: expires,
            created_by: None,
        })
        .await
        .expect("token");
    token.expose_secret().to_string()
}

/// The class written into a fresh database (a SQLite file, or a PostgreSQL database of
/// its own with `QUARTERCAR_TEST_BACKEND=postgres`) and the app serving it.
pub async fn class_app() -> (Class, TestApp) {
    let dir = tempfile::tempdir().expect("temp dir");
    let database = if crate::postgres::selected() {
        crate::postgres::fresh_database().await
    } else {
        dir.path().join("class.db").display().to_string()
    };
    let class = write_class(&database).await;
    let app = crate::helpers::start_app_at_database(dir, &database, |_| {}).await;
    (class, app)
}

/// Writes the class into the database of `db` (before the app starts on it).
pub async fn write_class(db: &str) -> Class {
    let store = Store::open(db).await.expect("store");
    let course = store
        .create_course(&NewCourse {
            code: "VD-101",
            title: "Vehicle dynamics",
            term: Some("2026-2"),
            term_ends_at: Some("2099-12-31T23:59:59Z"),
        })
        .await
        .expect("course");
    let other = store
        .create_course(&NewCourse {
            code: "VD-202",
            title: "Other course",
            term: None,
            term_ends_at: None,
        })
        .await
        .expect("other course");
    let team_a = store.create_team(&course.id, "Team A").await.expect("A");
    let team_b = store.create_team(&course.id, "Team B").await.expect("B");
    let mut people = BTreeMap::new();
    let mut auth = BTreeMap::new();
    let enrolled = [
        (
            Caller::StudentA,
            "ana",
            Role::Student,
            Some(&team_a.id),
            &course.id,
        ),
        (
            Caller::StudentB,
            "bruno",
            Role::Student,
            Some(&team_b.id),
            &course.id,
        ),
        (Caller::Ta, "tiago", Role::Ta, None, &course.id),
        (
            Caller::Instructor,
            "ines",
            Role::Instructor,
            None,
            &course.id,
        ),
        (
            Caller::OtherInstructor,
            "otto",
            Role::Instructor,
            None,
            &other.id,
        ),
    ];
    for (caller, username, role, team, in_course) in enrolled {
        let person = store
            .create_person(username, &username.to_uppercase())
            .await
            .expect("person");
        store
            .enroll(&person.id, in_course, role, team)
            .await
            .expect("enroll");
        let secret = token(
            &store,
            username,
            TokenOwner::Person(person.id.clone()),
            in_course,
            Scopes::ALL,
            None,
        )
        .await;
        auth.insert(caller, format!("Bearer {secret}"));
        people.insert(caller, person.id);
    }
    let admin = store
        .create_person("root", "Site admin")
        .await
        .expect("admin");
    store
        .set_site_admin(&admin.id, true)
        .await
        .expect("site admin");
    let secret = token(
        &store,
        "root",
        TokenOwner::Person(admin.id.clone()),
        &course.id,
        Scopes::ALL,
        None,
    )
    .await;
    auth.insert(Caller::SiteAdmin, format!("Bearer {secret}"));
    people.insert(Caller::SiteAdmin, admin.id);
    let bench = token(
        &store,
        "bench A",
        TokenOwner::Team(team_a.id.clone()),
        &course.id,
        Scopes::RUNS,
        None,
    )
    .await;
    auth.insert(Caller::BenchA, format!("Bearer {bench}"));
    let ana = people[&Caller::StudentA].clone();
    let expired = token(
        &store,
        "old",
        TokenOwner::Person(ana.clone()),
        &course.id,
        Scopes::ALL,
        Some("2001-01-01T00:00:00Z"),
    )
    .await;
    auth.insert(Caller::Expired, format!("Bearer {expired}"));
    let revoked_text = token(
        &store,
        "leaked",
        TokenOwner::Person(ana),
        &course.id,
        Scopes::ALL,
        None,
    )
    .await;
    let revoked = store
        .list_tokens(Some(&course.id))
        .await
        .expect("tokens")
        .into_iter()
        .find(|t| t.name == "leaked")
        .expect("the leaked token");
    store.revoke_token(&revoked.id).await.expect("revoke");
    auth.insert(Caller::Revoked, format!("Bearer {revoked_text}"));
    auth.insert(Caller::Malformed, "Bearer qc_not-a-token".into());
    auth.insert(
        Caller::Unknown,
        format!("Bearer {}", ApiToken::generate().expose_secret()),
    );
    store.close().await;
    Class {
        course: course.id,
        other_course: other.id,
        team_a: team_a.id,
        team_b: team_b.id,
        auth,
        people,
    }
}

impl Class {
    /// A request of `caller` (with its credential, if any).
    pub fn request(
        &self,
        app: &TestApp,
        caller: Caller,
        method: reqwest::Method,
        path: &str,
    ) -> reqwest::RequestBuilder {
        let builder = app.client.request(method, app.url(path));
        match self.auth.get(&caller) {
            Some(value) => builder.header("authorization", value),
            None => builder,
        }
    }

    /// Simulates a small run as `caller`; returns its id.
    pub async fn simulate(&self, app: &TestApp, caller: Caller, name: &str) -> String {
        let body: Value = self
            .request(
                app,
                caller,
                reqwest::Method::POST,
                "/api/v1/simulations?wait=30",
            )
            .json(&small_simulation(name))
            .send()
            .await
            .expect("post")
            .json()
            .await
            .expect("run");
        body["id"]
            .as_str()
            .unwrap_or_else(|| panic!("no run id in {body}"))
            .to_string()
    }
}

/// A simulation that finishes at once.
pub fn small_simulation(name: &str) -> Value {
    json!({
        "name": name,
        "params": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000},
        "excitation": {"kind": "none"}, "initial": {"z_s": 0.01},
        "duration_s": 1, "sample_rate_hz": 100
    })
}
