//! The caller of a request, resolved from its credential: the local owner of a personal
//! database, a person (through a page session or their API token), or a team's bench
//! token. Course facts that decide what a caller sees (whether results are released,
//! whether team names show) are read when the credential is, so one request sees one
//! consistent state.

use super::{Role, Scopes};
use crate::store::{CourseId, PersonId, TeamId, TokenId};

/// Who is acting.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Actor {
    /// Personal mode: the one user of a database without accounts, who may do everything.
    LocalOwner,
    /// A person with an account.
    Person(Person),
    /// A team bench token: the lab PC of one team, acting as a student of that team.
    Bench(Bench),
}

/// A signed-in person.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Person {
    pub id: PersonId,
    pub username: String,
    pub display_name: String,
    pub site_admin: bool,
    pub memberships: Vec<Membership>,
    /// What the credential allows: every scope for a page session, the token's own for a
    /// token.
    pub scopes: Scopes,
    pub credential: Credential,
}

/// How a person proved who they are.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Credential {
    /// A page session (a cookie): state-changing requests must be same-origin.
    Session,
    /// An API token (`Authorization: Bearer`).
    Token(TokenId),
}

/// A team's bench token.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Bench {
    pub token: TokenId,
    /// The token's name, as the audit log shows it.
    pub name: String,
    /// The course and team it acts for (role: student).
    pub membership: Membership,
    pub scopes: Scopes,
}

/// A person's place in one course.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Membership {
    pub course: CourseId,
    pub course_code: String,
    pub role: Role,
    /// A student's team (staff have none).
    pub team: Option<TeamId>,
    /// Whether the course's results are released (its release instant has passed).
    pub released: bool,
    /// Whether, once released, students see other teams' names.
    pub show_team_names: bool,
}

impl Actor {
    /// Who the caller is, as a stable text no other caller has: `local`, `person:` and
    /// their id, or `bench:` and the token's id.
    #[must_use]
    pub fn principal(&self) -> String {
        match self {
            Self::LocalOwner => "local".into(),
            Self::Person(p) => format!("person:{}", p.id),
            Self::Bench(b) => format!("bench:{}", b.token),
        }
    }

    /// The scopes the credential carries (every scope for the local owner).
    #[must_use]
    pub fn scopes(&self) -> Scopes {
        match self {
            Self::LocalOwner => Scopes::ALL,
            Self::Person(p) => p.scopes,
            Self::Bench(b) => b.scopes,
        }
    }

    /// The memberships the caller acts through.
    #[must_use]
    pub fn memberships(&self) -> &[Membership] {
        match self {
            Self::LocalOwner => &[],
            Self::Person(p) => &p.memberships,
            Self::Bench(b) => std::slice::from_ref(&b.membership),
        }
    }

    /// The caller's membership of `course`.
    #[must_use]
    pub fn membership(&self, course: &CourseId) -> Option<&Membership> {
        self.memberships().iter().find(|m| &m.course == course)
    }

    /// The local owner or a site admin: no course limits them.
    #[must_use]
    pub fn is_unlimited(&self) -> bool {
        match self {
            Self::LocalOwner => true,
            Self::Person(p) => p.site_admin,
            Self::Bench(_) => false,
        }
    }

    /// Whether a state-changing request must prove it is same-origin (cookie sessions).
    #[must_use]
    pub fn uses_cookie(&self) -> bool {
        matches!(
            self,
            Self::Person(Person {
                credential: Credential::Session,
                ..
            })
        )
    }

    /// How the audit log names the caller: `local`, a username, or `token:<name>`.
    #[must_use]
    pub fn audit_label(&self) -> String {
        match self {
            Self::LocalOwner => "local".into(),
            Self::Person(p) => p.username.clone(),
            Self::Bench(b) => format!("token:{}", b.name),
        }
    }

    /// The owner whose uploads this actor's are compared with for duplicates: stable
    /// across restarts, and distinct for every owner a database may have.
    #[must_use]
    pub fn owner_key(&self) -> String {
        match self {
            Self::LocalOwner => "local".into(),
            Self::Person(p) => format!("person:{}", p.id),
            Self::Bench(b) => format!(
                "team:{}",
                b.membership.team.as_ref().map_or("", |t| t.as_str())
            ),
        }
    }
}
