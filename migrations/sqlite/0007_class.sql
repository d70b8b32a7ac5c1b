-- The class database: courses with their teams, people (accounts) enrolled in courses
-- with a role, API tokens, page sessions, one-time set-password links and the audit log.
-- Every run and job records the course, team and author it belongs to; rows written
-- before this migration (personal mode) have none, and belong to the local owner until
-- `quartercar admin assign-runs` hands them to a course.
--
-- No secret is stored: tokens, session ids and set-password links are kept as the
-- lower-case hex SHA-256 of their text (they are 256-bit random values, so a fast hash is
-- the right one), passwords as argon2id PHC strings. Times are RFC 3339 UTC text.

create table courses (
    seq                integer primary key,
    id                 text    not null unique,
    code               text    not null unique,
    title              text    not null,
    term               text,
    -- Tokens of the course expire here unless created with another date.
    term_ends_at       text,
    -- Before this instant students see only their own team's runs.
    results_release_at text,
    -- After release, whether students see the names of other teams.
    show_team_names    integer not null default 0 check (show_team_names in (0, 1)),
    created_at         text    not null
) strict;

create table teams (
    seq        integer primary key,
    id         text    not null unique,
    course_seq integer not null references courses (seq) on delete cascade,
    name       text    not null,
    created_at text    not null,
    unique (course_seq, name)
) strict;

create table people (
    seq           integer primary key,
    id            text    not null unique,
    -- Compared case-insensitively: `Ana` and `ana` are one person.
    username      text    not null unique collate nocase,
    display_name  text    not null,
    -- argon2id PHC string; null until the person sets a password through a link.
    password_hash text,
    site_admin    integer not null default 0 check (site_admin in (0, 1)),
    created_at    text    not null
) strict;

create table enrollments (
    person_seq integer not null references people (seq) on delete cascade,
    course_seq integer not null references courses (seq) on delete cascade,
    role       text    not null check (role in ('student', 'ta', 'instructor')),
    -- A student's team; staff have none.
    team_seq   integer references teams (seq) on delete set null,
    created_at text    not null,
    primary key (person_seq, course_seq)
) strict;

create index enrollments_course on enrollments (course_seq, role);

create table api_tokens (
    seq          integer primary key,
    id           text    not null unique,
    name         text    not null,
    -- The token's first characters after `qc_`: an indexed lookup before the hash is
    -- compared, and what the token list shows to tell tokens apart.
    lookup       text    not null unique,
    hash         text    not null check (length(hash) = 64),
    -- A person's token acts as that person (within its scopes); a team bench token acts
    -- for one team of one course.
    person_seq   integer references people (seq) on delete cascade,
    team_seq     integer references teams (seq) on delete cascade,
    course_seq   integer references courses (seq) on delete cascade,
    scopes       text    not null,
    created_by   integer references people (seq) on delete set null,
    created_at   text    not null,
    expires_at   text,
    last_used_at text,
    revoked_at   text,
    check ((person_seq is null) <> (team_seq is null))
) strict;

create index api_tokens_person on api_tokens (person_seq);
create index api_tokens_team on api_tokens (team_seq);

create table sessions (
    hash         text    primary key check (length(hash) = 64),
    person_seq   integer not null references people (seq) on delete cascade,
    created_at   text    not null,
    last_seen_at text    not null,
    -- Absolute expiry; idle expiry is `last_seen_at` plus the server's idle limit.
    expires_at   text    not null
) strict, without rowid;

create index sessions_person on sessions (person_seq);
create index sessions_expires on sessions (expires_at);

create table password_links (
    hash       text    primary key check (length(hash) = 64),
    person_seq integer not null references people (seq) on delete cascade,
    created_at text    not null,
    expires_at text    not null,
    used_at    text
) strict, without rowid;

create table audit (
    seq        integer primary key,
    at         text    not null,
    -- Who acted: a username, `token:<name>`, `admin` (the command line) or `local`.
    actor      text    not null,
    course_seq integer references courses (seq) on delete set null,
    -- login, login_failed, logout, token_created, token_revoked, run_deleted,
    -- job_cancelled, role_changed, person_added, person_removed, password_reset,
    -- release_changed, runs_assigned, course_created.
    action     text    not null,
    target     text,
    detail     text
) strict;

create index audit_course_seq on audit (course_seq, seq);

alter table runs add column course_seq integer references courses (seq) on delete set null;
alter table runs add column team_seq integer references teams (seq) on delete set null;
alter table runs add column author_seq integer references people (seq) on delete set null;
create index runs_course_team_seq on runs (course_seq, team_seq, seq);

alter table jobs add column course_seq integer references courses (seq) on delete set null;
alter table jobs add column team_seq integer references teams (seq) on delete set null;
alter table jobs add column author_seq integer references people (seq) on delete set null;
