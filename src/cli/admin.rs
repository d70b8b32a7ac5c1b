//! `quartercar admin …`: a class's accounts from the command line, on the database file
//! itself (the server may keep running: writes wait for its lock). Every action appends
//! an audit row whose actor is `admin`. Secrets (set-password links, tokens) are printed
//! once and never stored.

use super::roster;
use crate::access::roster::{RosterLine, check_line, check_username};
use crate::access::{Role, Scopes};
use crate::auth::{ApiToken, Secret};
use crate::store::{Course, NewAudit, NewCourse, NewMember, NewToken, Store, TokenOwner};
use anyhow::{Context, bail};
use std::path::PathBuf;

pub(super) use crate::service::accounts::PASSWORD_LINK_LIFETIME as LINK_LIFETIME;
use crate::service::accounts::SET_PASSWORD_PATH as LINK_PATH;

#[derive(Debug, clap::Args)]
pub struct AdminArgs {
    #[command(subcommand)]
    pub command: AdminCommand,
    /// SQLite file path or sqlite:// URL, or postgres:// URL, of the database.
    #[arg(
        long,
        global = true,
        env = "QUARTERCAR_DATABASE",
        default_value = "./quartercar.db"
    )]
    pub database: String,
    /// The server's address as students reach it (`https://lab.example.edu`): links are
    /// then printed absolute as well.
    #[arg(long, global = true, env = "QUARTERCAR_BASE_URL")]
    pub base_url: Option<String>,
}

#[derive(Debug, clap::Subcommand)]
pub enum AdminCommand {
    /// Create a course and its first instructor; prints a set-password link and an API
    /// token once.
    Init {
        #[arg(long)]
        course: String,
        #[arg(long)]
        title: String,
        #[arg(long)]
        term: Option<String>,
        /// When the term ends (YYYY-MM-DD, the end of that day in UTC, or RFC 3339):
        /// the course's tokens expire then.
        #[arg(long)]
        term_ends: Option<String>,
        #[arg(long)]
        instructor: String,
        /// The instructor's name (default: the username).
        #[arg(long)]
        name: Option<String>,
    },
    /// Enroll a person (created when new) in a course; prints their set-password link.
    AddPerson {
        #[arg(long)]
        course: String,
        #[arg(long)]
        username: String,
        #[arg(long)]
        name: String,
        #[arg(long, value_parser = parse_role)]
        role: Role,
        /// A student's team (created when missing).
        #[arg(long)]
        team: Option<String>,
    },
    /// End a person's enrollment in a course.
    RemovePerson {
        #[arg(long)]
        course: String,
        #[arg(long)]
        username: String,
    },
    /// Enroll everyone of a CSV file (`username,name,team,role`), all or none; writes
    /// their set-password links as CSV (`username,name,team,link`).
    ImportRoster {
        #[arg(long)]
        course: String,
        file: PathBuf,
        /// Write the links here instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// A new set-password link for a person; their page sessions end.
    ResetPassword {
        #[arg(long)]
        username: String,
    },
    /// List or revoke API tokens.
    Tokens {
        #[command(subcommand)]
        command: TokensCommand,
    },
    /// Create a team's bench token (runs:read runs:write) and print it once.
    BenchToken {
        #[arg(long)]
        course: String,
        #[arg(long)]
        team: String,
        /// What the token is for (`bench PC 3`).
        #[arg(long)]
        name: String,
    },
    /// Hand every run and job that belongs to no course to a team of a course.
    AssignRuns {
        #[arg(long)]
        course: String,
        #[arg(long)]
        team: String,
        #[arg(long)]
        author: String,
    },
    /// Make a person a site administrator.
    AddSiteAdmin {
        #[arg(long)]
        username: String,
    },
}

#[derive(Debug, clap::Subcommand)]
pub enum TokensCommand {
    /// Every token (or a course's), newest first; never the secret.
    List {
        #[arg(long)]
        course: Option<String>,
    },
    /// Revoke a token by its id.
    Revoke { id: String },
}

fn parse_role(text: &str) -> Result<Role, String> {
    Role::parse(text).ok_or_else(|| "one of student, ta, instructor".to_string())
}

/// A term's end: a bare date is the end of that day in UTC.
fn term_end(text: &str) -> String {
    if text.len() == 10 {
        format!("{text}T23:59:59.999Z")
    } else {
        text.to_string()
    }
}

pub(super) async fn run(args: &AdminArgs) -> anyhow::Result<()> {
    let store = Store::open(&args.database)
        .await
        .with_context(|| format!("opening {}", args.database))?;
    let result = Admin {
        store: &store,
        base_url: args.base_url.as_deref(),
    }
    .dispatch(&args.command)
    .await;
    store.close().await;
    result
}

pub(super) struct Admin<'a> {
    pub(super) store: &'a Store,
    base_url: Option<&'a str>,
}

impl Admin<'_> {
    async fn dispatch(&self, command: &AdminCommand) -> anyhow::Result<()> {
        match command {
            AdminCommand::Init {
                course,
                title,
                term,
                term_ends,
                instructor,
                name,
            } => {
                self.init(
                    course,
                    title,
                    term.as_deref(),
                    term_ends.as_deref(),
                    instructor,
                    name.as_deref(),
                )
                .await
            }
            AdminCommand::AddPerson {
                course,
                username,
                name,
                role,
                team,
            } => {
                self.add_person(course, username, name, *role, team.as_deref())
                    .await
            }
            AdminCommand::RemovePerson { course, username } => {
                let course = self.course(course).await?;
                let person = self.person(username).await?;
                self.store
                    .unenroll(&person.id, &course.id)
                    .await
                    .with_context(|| format!("{username} is not enrolled in {}", course.code))?;
                self.audit(
                    Some(&course),
                    "person_removed",
                    Some(&person.username),
                    None,
                )
                .await?;
                eprintln!(
                    "quartercar: {} removed from {}",
                    person.username, course.code
                );
                Ok(())
            }
            AdminCommand::ImportRoster { course, file, out } => {
                roster::import(self, course, file, out.as_deref()).await
            }
            AdminCommand::ResetPassword { username } => {
                let person = self.person(username).await?;
                let link = Secret::generate();
                self.store
                    .create_password_link(&link.sha256_hex(), &person.id, LINK_LIFETIME)
                    .await?;
                self.store.delete_sessions_of(&person.id).await?;
                self.audit(None, "password_reset", Some(&person.username), None)
                    .await?;
                self.print_link(&link);
                Ok(())
            }
            AdminCommand::Tokens {
                command: TokensCommand::List { course },
            } => {
                let course = match course {
                    Some(code) => Some(self.course(code).await?.id),
                    None => None,
                };
                println!("id\tname\tholder\tscopes\texpires_at\tlast_used_at\trevoked_at");
                for t in self.store.list_tokens(course.as_ref()).await? {
                    let holder = match &t.holder {
                        crate::store::TokenHolder::Person { username, .. } => username.clone(),
                        crate::store::TokenHolder::Team { name, .. } => format!("team {name}"),
                    };
                    let or_dash = |v: &Option<String>| v.clone().unwrap_or_else(|| "-".into());
                    println!(
                        "{}\t{} (qc_{}…)\t{holder}\t{}\t{}\t{}\t{}",
                        t.id,
                        t.name,
                        t.lookup,
                        t.scopes,
                        or_dash(&t.expires_at),
                        or_dash(&t.last_used_at),
                        or_dash(&t.revoked_at)
                    );
                }
                Ok(())
            }
            AdminCommand::Tokens {
                command: TokensCommand::Revoke { id },
            } => {
                let token = crate::store::TokenId::from_client(id);
                let info = self
                    .store
                    .revoke_token(&token)
                    .await
                    .with_context(|| format!("token {id}"))?;
                let course = match &info.course {
                    Some(c) => Some(self.store.get_course(c).await?),
                    None => None,
                };
                self.audit(course.as_ref(), "token_revoked", Some(&info.name), Some(id))
                    .await?;
                eprintln!("quartercar: token {} ({}) revoked", info.id, info.name);
                Ok(())
            }
            AdminCommand::BenchToken { course, team, name } => {
                let course = self.course(course).await?;
                let team = self
                    .store
                    .team_by_name(&course.id, team)
                    .await
                    .with_context(|| format!("no team {team} in {}", course.code))?;
                let token = self
                    .new_token(
                        name,
                        TokenOwner::Team(team.id.clone()),
                        &course,
                        Scopes::RUNS,
                    )
                    .await?;
                println!("token: {}", token.expose_secret());
                eprintln!(
                    "quartercar: the token of team {} is shown once: keep it on the bench computer",
                    team.name
                );
                Ok(())
            }
            AdminCommand::AssignRuns {
                course,
                team,
                author,
            } => {
                let course = self.course(course).await?;
                let team = self
                    .store
                    .team_by_name(&course.id, team)
                    .await
                    .with_context(|| format!("no team {team} in {}", course.code))?;
                let author = self.person(author).await?;
                let (runs, jobs) = self
                    .store
                    .assign_runs(&course.id, &team.id, &author.id)
                    .await?;
                let detail = format!(
                    "{runs} runs, {jobs} jobs to team {} by {}",
                    team.name, author.username
                );
                self.audit(
                    Some(&course),
                    "runs_assigned",
                    Some(&team.name),
                    Some(&detail),
                )
                .await?;
                println!("{detail}");
                Ok(())
            }
            AdminCommand::AddSiteAdmin { username } => {
                let person = self.person(username).await?;
                self.store.set_site_admin(&person.id, true).await?;
                self.audit(
                    None,
                    "role_changed",
                    Some(&person.username),
                    Some("site admin"),
                )
                .await?;
                eprintln!("quartercar: {} is a site administrator", person.username);
                Ok(())
            }
        }
    }

    async fn init(
        &self,
        code: &str,
        title: &str,
        term: Option<&str>,
        term_ends: Option<&str>,
        instructor: &str,
        name: Option<&str>,
    ) -> anyhow::Result<()> {
        check_username(instructor).map_err(anyhow::Error::msg)?;
        let term_ends = term_ends.map(term_end);
        let course = match self
            .store
            .create_course(&NewCourse {
                code,
                title,
                term,
                term_ends_at: term_ends.as_deref(),
            })
            .await
        {
            Err(crate::store::StoreError::Conflict(_)) => {
                bail!("course {code} exists: nothing changed")
            }
            other => other?,
        };
        self.audit(Some(&course), "course_created", Some(code), Some(title))
            .await?;
        let link = Secret::generate();
        let member = NewMember {
            username: instructor,
            display_name: name.unwrap_or(instructor),
            role: Role::Instructor,
            team: None,
            link_hash: &link.sha256_hex(),
            link_lifetime: LINK_LIFETIME,
        };
        let added = self.store.add_members(&course.id, &[member]).await?;
        let (person, link_stored) = &added[0];
        self.audit(
            Some(&course),
            "person_added",
            Some(&person.username),
            Some("instructor"),
        )
        .await?;
        let scopes = Scopes::ALL;
        let token = self
            .new_token(
                "admin init",
                TokenOwner::Person(person.id.clone()),
                &course,
                scopes,
            )
            .await?;
        println!("course: {}", course.code);
        println!("instructor: {}", person.username);
        if *link_stored {
            self.print_link(&link);
        }
        println!("token: {}", token.expose_secret());
        eprintln!(
            "quartercar: the link (valid {} days) and the token ({scopes}) are shown once",
            LINK_LIFETIME.as_secs() / 86_400
        );
        Ok(())
    }

    async fn add_person(
        &self,
        code: &str,
        username: &str,
        name: &str,
        role: Role,
        team: Option<&str>,
    ) -> anyhow::Result<()> {
        let line = RosterLine {
            username: username.into(),
            name: name.into(),
            team: team.map(Into::into),
            role,
        };
        check_line(&line).map_err(anyhow::Error::msg)?;
        let course = self.course(code).await?;
        let link = Secret::generate();
        let hash = link.sha256_hex();
        let added = self
            .store
            .add_members(
                &course.id,
                &[NewMember::of_roster(&line, &hash, LINK_LIFETIME)],
            )
            .await?;
        let (person, link_stored) = &added[0];
        self.audit(
            Some(&course),
            "person_added",
            Some(&person.username),
            Some(role.name()),
        )
        .await?;
        if *link_stored {
            self.print_link(&link);
        } else {
            eprintln!("quartercar: {} already has a password", person.username);
        }
        Ok(())
    }

    async fn new_token(
        &self,
        name: &str,
        owner: TokenOwner,
        course: &Course,
        scopes: Scopes,
    ) -> anyhow::Result<ApiToken> {
        let token = ApiToken::generate();
        let info = self
            .store
            .create_token(&NewToken {
                name,
                lookup: token.lookup(),
                hash: &token.sha256_hex(),
                owner,
                course: Some(&course.id),
                scopes,
                expires_at: None,
                created_by: None,
            })
            .await?;
        self.audit(
            Some(course),
            "token_created",
            Some(name),
            Some(info.id.as_str()),
        )
        .await?;
        Ok(token)
    }

    pub(super) fn link(&self, link: &Secret) -> String {
        let path = format!("{LINK_PATH}{}", link.expose_secret());
        match self.base_url {
            Some(base) => format!("{}{path}", base.trim_end_matches('/')),
            None => path,
        }
    }

    fn print_link(&self, link: &Secret) {
        println!("link: {LINK_PATH}{}", link.expose_secret());
        if self.base_url.is_some() {
            println!("url: {}", self.link(link));
        }
    }

    pub(super) async fn course(&self, code: &str) -> anyhow::Result<Course> {
        self.store
            .course_by_code(code)
            .await
            .with_context(|| format!("no course {code}"))
    }

    async fn person(&self, username: &str) -> anyhow::Result<crate::store::Person> {
        self.store
            .person_by_username(username)
            .await
            .with_context(|| format!("no person {username}"))
    }

    pub(super) async fn audit(
        &self,
        course: Option<&Course>,
        action: &str,
        target: Option<&str>,
        detail: Option<&str>,
    ) -> anyhow::Result<()> {
        self.store
            .append_audit(&NewAudit {
                actor: "admin",
                course: course.map(|c| &c.id),
                action,
                target,
                detail,
            })
            .await?;
        Ok(())
    }
}
