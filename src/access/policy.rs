//! Who may do what, as the course's table of rights says (README, "Accounts and
//! permissions"). Every use case asks one of these before it reads or changes anything;
//! whatever they do not grant is denied.
//!
//! - A resource of a course the caller cannot see is [`Denial::Hidden`] (served as `404`,
//!   as if it did not exist: ids cannot be probed); one the caller sees but may not change
//!   is [`Denial::Forbidden`] (`403`); a credential without the scope is `403` too.
//! - Students (and team bench tokens) see their own team's runs and the runs staff
//!   published to the course (those with no team); other teams' runs only after the
//!   course's release instant, and then without team or author names unless the course
//!   shows them. They change (delete, cancel) their own team's runs until release.
//! - Teaching assistants and instructors see and change every run of their course; only
//!   instructors administer it (roster, teams, tokens, release date, audit); TAs read the
//!   roster.
//! - Site admins and the local owner of a personal database are limited by nothing.

use super::actor::Actor;
use super::{Role, Scope};
use crate::store::{CourseId, Owner, Visibility};

/// Why something is refused.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Denial {
    /// The caller may not know the resource exists (`404`).
    Hidden,
    /// The caller sees the resource but may not do this (`403`), with the reason.
    Forbidden(String),
}

/// How much of a readable run the caller sees.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sight {
    Full,
    /// Another team's run after release in a course that hides team names: the run without
    /// its team and author.
    Anonymised,
}

fn forbidden(reason: impl Into<String>) -> Denial {
    Denial::Forbidden(reason.into())
}

impl Actor {
    /// Requires `scope` of the credential.
    ///
    /// # Errors
    /// [`Denial::Forbidden`] naming the missing scope.
    pub fn require(&self, scope: Scope) -> Result<(), Denial> {
        if self.scopes().contains(scope) {
            Ok(())
        } else {
            Err(forbidden(format!(
                "this token lacks the `{}` scope",
                scope.name()
            )))
        }
    }

    /// Where what this caller creates (a simulation, an upload, a fit, a sweep) is stored:
    /// nobody's for the local owner and for site admins outside any course; a student's in
    /// their team; staff's in their course with no team (published to the course). A
    /// person in several courses acts in the first they joined.
    ///
    /// # Errors
    /// Without `runs:write`; a student with no team.
    pub fn home(&self) -> Result<Owner, Denial> {
        self.require(Scope::RunsWrite)?;
        let author = match self {
            Self::LocalOwner => return Ok(Owner::NONE),
            Self::Person(p) => Some(p.id.clone()),
            Self::Bench(_) => None,
        };
        let Some(m) = self.memberships().first() else {
            return if self.is_unlimited() {
                Ok(Owner {
                    author,
                    ..Owner::NONE
                })
            } else {
                Err(forbidden("you are not enrolled in a course"))
            };
        };
        if m.role == Role::Student && m.team.is_none() {
            return Err(forbidden(
                "you are in no team yet: ask your instructor to put you in one",
            ));
        }
        Ok(Owner {
            course: Some(m.course.clone()),
            team: m.team.clone(),
            author,
        })
    }

    /// Whether, and how much of, a run (or job) of `owner` the caller may read.
    ///
    /// # Errors
    /// Without `runs:read`; [`Denial::Hidden`] for what the caller may not see.
    pub fn read(&self, owner: &Owner) -> Result<Sight, Denial> {
        if self.is_unlimited() {
            return self.require(Scope::RunsRead).map(|()| Sight::Full);
        }
        let m = owner
            .course
            .as_ref()
            .and_then(|c| self.membership(c))
            .ok_or(Denial::Hidden)?;
        self.require(Scope::RunsRead)?;
        let own_team = match (&owner.team, &m.team) {
            (None, _) => true,
            (Some(t), Some(mine)) => t == mine,
            (Some(_), None) => false,
        };
        if m.role.is_staff() || own_team {
            Ok(Sight::Full)
        } else if !m.released {
            Err(Denial::Hidden)
        } else if m.show_team_names {
            Ok(Sight::Full)
        } else {
            Ok(Sight::Anonymised)
        }
    }

    /// Whether the caller may delete a run of `owner` or cancel its job.
    ///
    /// # Errors
    /// [`Denial::Hidden`] for what the caller may not see; [`Denial::Forbidden`] for what
    /// it sees but may not change.
    pub fn change(&self, owner: &Owner) -> Result<(), Denial> {
        self.read(owner)?;
        self.require(Scope::RunsWrite)?;
        if self.is_unlimited() {
            return Ok(());
        }
        let m = owner
            .course
            .as_ref()
            .and_then(|c| self.membership(c))
            .ok_or(Denial::Hidden)?;
        if m.role.is_staff() {
            return Ok(());
        }
        match (&owner.team, &m.team) {
            (Some(t), Some(mine)) if t == mine => {
                if m.released {
                    Err(forbidden(
                        "the course's results are released: only staff change them now",
                    ))
                } else {
                    Ok(())
                }
            }
            (None, _) => Err(forbidden(
                "runs published by the course's staff are read-only",
            )),
            _ => Err(forbidden("this run belongs to another team")),
        }
    }

    /// The runs a list may show the caller.
    #[must_use]
    pub fn visibility(&self) -> Visibility {
        if self.is_unlimited() {
            return Visibility::All;
        }
        let (mut courses, mut teams, mut published) = (Vec::new(), Vec::new(), Vec::new());
        for m in self.memberships() {
            if m.role.is_staff() || m.released {
                courses.push(m.course.clone());
            } else {
                teams.extend(m.team.clone());
                published.push(m.course.clone());
            }
        }
        Visibility::Some {
            courses,
            teams,
            published,
        }
    }

    /// Administering `course`: roster, teams, tokens of others, release date, audit.
    ///
    /// # Errors
    /// [`Denial::Hidden`] outside the course; [`Denial::Forbidden`] below instructor or
    /// without `course:admin`.
    pub fn administer(&self, course: &CourseId) -> Result<(), Denial> {
        self.course_right(course, |role| role == Role::Instructor, "instructors")?;
        self.require(Scope::CourseAdmin)
    }

    /// Reading the roster of `course` (staff).
    ///
    /// # Errors
    /// As [`Self::administer`], for TAs and instructors.
    pub fn read_roster(&self, course: &CourseId) -> Result<(), Denial> {
        self.course_right(course, Role::is_staff, "the course's staff")?;
        self.require(Scope::RunsRead)
    }

    /// Creating courses and site admins.
    ///
    /// # Errors
    /// [`Denial::Forbidden`] for anyone but a site admin (or the local owner).
    pub fn create_courses(&self) -> Result<(), Denial> {
        if self.is_unlimited() {
            self.require(Scope::CourseAdmin)
        } else {
            Err(forbidden("only site admins create courses"))
        }
    }

    fn course_right(
        &self,
        course: &CourseId,
        allowed: impl Fn(Role) -> bool,
        who: &str,
    ) -> Result<(), Denial> {
        if self.is_unlimited() {
            return Ok(());
        }
        let m = self.membership(course).ok_or(Denial::Hidden)?;
        if allowed(m.role) {
            Ok(())
        } else {
            Err(forbidden(format!("only {who} may do this")))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::access::{Bench, Credential, Membership, Person, Scopes};
    use crate::store::{PersonId, TeamId, TokenId};

    struct Class {
        course: CourseId,
        other_course: CourseId,
        team_a: TeamId,
        team_b: TeamId,
    }

    fn class() -> Class {
        Class {
            course: CourseId::from_client("c1"),
            other_course: CourseId::from_client("c2"),
            team_a: TeamId::from_client("ta"),
            team_b: TeamId::from_client("tb"),
        }
    }

    fn member(course: &CourseId, role: Role, team: Option<&TeamId>, released: bool) -> Membership {
        Membership {
            course: course.clone(),
            course_code: "VD".into(),
            role,
            team: team.cloned(),
            released,
            show_team_names: false,
        }
    }

    fn person(memberships: Vec<Membership>, site_admin: bool, scopes: Scopes) -> Actor {
        Actor::Person(Person {
            id: PersonId::from_client("p"),
            username: "ana".into(),
            display_name: "Ana".into(),
            site_admin,
            memberships,
            scopes,
            credential: Credential::Session,
        })
    }

    fn owned(course: &CourseId, team: Option<&TeamId>) -> Owner {
        Owner {
            course: Some(course.clone()),
            team: team.cloned(),
            author: None,
        }
    }

    #[test]
    fn students_see_their_team_and_published_runs_and_other_teams_only_after_release() {
        let c = class();
        for released in [false, true] {
            let student = person(
                vec![member(&c.course, Role::Student, Some(&c.team_a), released)],
                false,
                Scopes::ALL,
            );
            let own = owned(&c.course, Some(&c.team_a));
            let other = owned(&c.course, Some(&c.team_b));
            let published = owned(&c.course, None);
            assert_eq!(student.read(&own), Ok(Sight::Full));
            assert_eq!(student.read(&published), Ok(Sight::Full));
            let expected = if released {
                Ok(Sight::Anonymised)
            } else {
                Err(Denial::Hidden)
            };
            assert_eq!(student.read(&other), expected, "released: {released}");
            assert_eq!(
                student.read(&owned(&c.other_course, None)),
                Err(Denial::Hidden)
            );
            assert_eq!(student.read(&Owner::NONE), Err(Denial::Hidden));
            // Changes: own team until release only; never another team's or staff's runs.
            assert_eq!(student.change(&own).is_ok(), !released);
            assert!(matches!(
                student.change(&published),
                Err(Denial::Forbidden(_))
            ));
            let other_change = student.change(&other);
            if released {
                assert!(matches!(other_change, Err(Denial::Forbidden(_))));
            } else {
                assert_eq!(other_change, Err(Denial::Hidden));
            }
        }
    }

    #[test]
    fn a_course_that_shows_names_shows_other_teams_in_full_after_release() {
        let c = class();
        let mut m = member(&c.course, Role::Student, Some(&c.team_a), true);
        m.show_team_names = true;
        let student = person(vec![m], false, Scopes::ALL);
        assert_eq!(
            student.read(&owned(&c.course, Some(&c.team_b))),
            Ok(Sight::Full)
        );
    }

    #[test]
    fn staff_see_and_change_their_course_only_and_only_instructors_administer() {
        let c = class();
        for role in [Role::Ta, Role::Instructor] {
            let staff = person(
                vec![member(&c.course, role, None, false)],
                false,
                Scopes::ALL,
            );
            let run = owned(&c.course, Some(&c.team_b));
            assert_eq!(staff.read(&run), Ok(Sight::Full));
            assert_eq!(staff.change(&run), Ok(()));
            assert_eq!(
                staff.read(&owned(&c.other_course, Some(&c.team_a))),
                Err(Denial::Hidden)
            );
            assert_eq!(staff.read_roster(&c.course), Ok(()));
            assert_eq!(
                staff.administer(&c.course).is_ok(),
                role == Role::Instructor
            );
            assert_eq!(staff.administer(&c.other_course), Err(Denial::Hidden));
            assert!(staff.create_courses().is_err());
            let home = staff.home().expect("staff create");
            assert_eq!(home.course, Some(c.course.clone()));
            assert_eq!(home.team, None);
        }
        let student = person(
            vec![member(&c.course, Role::Student, Some(&c.team_a), false)],
            false,
            Scopes::ALL,
        );
        assert!(matches!(
            student.read_roster(&c.course),
            Err(Denial::Forbidden(_))
        ));
        assert_eq!(student.home().expect("home").team, Some(c.team_a.clone()));
        let teamless = person(
            vec![member(&c.course, Role::Student, None, false)],
            false,
            Scopes::ALL,
        );
        assert!(matches!(teamless.home(), Err(Denial::Forbidden(_))));
    }

    #[test]
    fn scopes_limit_a_token_below_its_owners_role() {
        let c = class();
        let read_only = person(
            vec![member(&c.course, Role::Instructor, None, false)],
            false,
            Scopes::default().with(Scope::RunsRead),
        );
        let run = owned(&c.course, Some(&c.team_a));
        assert_eq!(read_only.read(&run), Ok(Sight::Full));
        assert!(matches!(read_only.change(&run), Err(Denial::Forbidden(_))));
        assert!(matches!(read_only.home(), Err(Denial::Forbidden(_))));
        assert!(matches!(
            read_only.administer(&c.course),
            Err(Denial::Forbidden(_))
        ));
        // Without runs:read, another course's run stays hidden rather than forbidden.
        let write_only = person(
            vec![member(&c.course, Role::Instructor, None, false)],
            false,
            Scopes::default().with(Scope::RunsWrite),
        );
        assert_eq!(
            write_only.read(&owned(&c.other_course, None)),
            Err(Denial::Hidden)
        );
        assert!(matches!(write_only.read(&run), Err(Denial::Forbidden(_))));
    }

    #[test]
    fn a_bench_token_acts_as_a_student_of_its_team() {
        let c = class();
        let bench = Actor::Bench(Bench {
            token: TokenId::from_client("t"),
            name: "bench A".into(),
            membership: member(&c.course, Role::Student, Some(&c.team_a), false),
            scopes: Scopes::RUNS,
        });
        assert_eq!(
            bench.read(&owned(&c.course, Some(&c.team_a))),
            Ok(Sight::Full)
        );
        assert_eq!(
            bench.read(&owned(&c.course, Some(&c.team_b))),
            Err(Denial::Hidden)
        );
        let home = bench.home().expect("bench uploads");
        assert_eq!((home.team, home.author), (Some(c.team_a.clone()), None));
        assert!(bench.read_roster(&c.course).is_err());
        assert!(!bench.uses_cookie());
        assert_eq!(bench.audit_label(), "token:bench A");
    }

    #[test]
    fn site_admins_and_the_local_owner_see_everything_and_lists_follow_reads() {
        let c = class();
        let admin = person(vec![], true, Scopes::ALL);
        for actor in [&admin, &Actor::LocalOwner] {
            assert_eq!(actor.read(&Owner::NONE), Ok(Sight::Full));
            assert_eq!(
                actor.change(&owned(&c.other_course, Some(&c.team_b))),
                Ok(())
            );
            assert_eq!(actor.create_courses(), Ok(()));
            assert_eq!(actor.visibility(), Visibility::All);
        }
        assert_eq!(Actor::LocalOwner.home(), Ok(Owner::NONE));
        let student = person(
            vec![
                member(&c.course, Role::Student, Some(&c.team_a), false),
                member(&c.other_course, Role::Student, Some(&c.team_b), true),
            ],
            false,
            Scopes::ALL,
        );
        assert_eq!(
            student.visibility(),
            Visibility::Some {
                courses: vec![c.other_course.clone()],
                teams: vec![c.team_a.clone()],
                published: vec![c.course.clone()],
            }
        );
    }
}
