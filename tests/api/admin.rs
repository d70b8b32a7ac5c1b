//! `quartercar admin …` end to end: the built binary on a real SQLite file.

use quartercar::auth::{ApiToken, Secret, hash_password};
use quartercar::store::Store;
use std::path::Path;
use std::process::{Command, Output};

fn admin(db: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_quartercar"))
        .arg("admin")
        .args(args)
        .arg("--database")
        .arg(db)
        .env_remove("QUARTERCAR_DATABASE")
        .env_remove("QUARTERCAR_BASE_URL")
        .output()
        .expect("the binary runs")
}

fn admin_ok(db: &Path, args: &[&str]) -> String {
    let out = admin(db, args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("UTF-8")
}

/// The value of the printed `key: value` line.
fn printed<'a>(stdout: &'a str, key: &str) -> &'a str {
    stdout
        .lines()
        .find_map(|l| l.strip_prefix(key).and_then(|l| l.strip_prefix(": ")))
        .unwrap_or_else(|| panic!("no {key} in {stdout}"))
}

fn init(db: &Path) -> Output {
    admin(
        db,
        &[
            "init",
            "--course",
            "MECH-4410",
            "--title",
            "Vehicle dynamics",
            "--term-ends",
            "2099-06-30",
            "--instructor",
            "prof",
            "--name",
            "Prof. X",
            "--base-url",
            "https://lab.example.edu/",
        ],
    )
}

#[tokio::test]
async fn admin_init_creates_the_course_once_and_its_token_authenticates() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("class.db");
    let first = init(&db);
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let stdout = String::from_utf8(first.stdout).unwrap();
    let link = printed(&stdout, "link");
    assert!(link.starts_with("/account/password?link="), "{link}");
    assert_eq!(
        printed(&stdout, "url"),
        format!("https://lab.example.edu{link}")
    );

    let again = init(&db);
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("exists"));

    let store = Store::open(db.to_str().unwrap()).await.unwrap();
    let token = ApiToken::parse(printed(&stdout, "token")).expect("a well-formed token");
    let grant = store
        .authenticate_token(token.lookup(), &token.sha256_hex())
        .await
        .unwrap()
        .grant()
        .expect("the printed token is valid");
    assert_eq!(
        grant.scopes.to_string(),
        "runs:read runs:write course:admin"
    );
    let course = store.course_by_code("MECH-4410").await.unwrap();
    assert_eq!(
        course.term_ends_at.as_deref(),
        Some("2099-06-30T23:59:59.999Z")
    );
    let roster = store.roster(&course.id).await.unwrap();
    assert_eq!(roster.len(), 1);
    assert_eq!(roster[0].person.display_name, "Prof. X");
    let audit = store.course_audit(&course.id, None, 10).await.unwrap();
    assert!(audit.iter().all(|a| a.actor == "admin"));
    let actions: Vec<&str> = audit.iter().map(|a| a.action.as_str()).collect();
    assert_eq!(actions, ["token_created", "person_added", "course_created"]);
    store.close().await;
}

#[tokio::test]
async fn admin_roster_import_is_all_or_nothing_and_names_the_bad_line() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("class.db");
    assert!(init(&db).status.success());
    let bad = dir.path().join("bad.csv");
    std::fs::write(
        &bad,
        "username,name,team,role\nana,Ana,A,student\nbo,Bo,A,dean\n",
    )
    .unwrap();
    let refused = admin(
        &db,
        &[
            "import-roster",
            "--course",
            "MECH-4410",
            bad.to_str().unwrap(),
        ],
    );
    assert!(!refused.status.success());
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert!(
        stderr.contains("line 3") && stderr.contains("nothing stored"),
        "{stderr}"
    );

    let good = dir.path().join("good.csv");
    std::fs::write(
        &good,
        "username,name,team,role\nana,=cmd(),A,student\nbo,Bo,B,student\n",
    )
    .unwrap();
    let links = dir.path().join("links.csv");
    admin_ok(
        &db,
        &[
            "import-roster",
            "--course",
            "MECH-4410",
            good.to_str().unwrap(),
            "--out",
            links.to_str().unwrap(),
        ],
    );
    let csv = std::fs::read_to_string(&links).unwrap();
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows[0], "username,name,team,link");
    assert!(
        rows[1].starts_with("ana,'=cmd(),A,/account/password?link="),
        "{csv}"
    );
    assert_eq!(rows.len(), 3);

    let store = Store::open(db.to_str().unwrap()).await.unwrap();
    let course = store.course_by_code("MECH-4410").await.unwrap();
    assert_eq!(store.roster(&course.id).await.unwrap().len(), 3);
    assert_eq!(store.list_teams(&course.id).await.unwrap().len(), 2);
    store.close().await;

    let twice = admin(
        &db,
        &[
            "import-roster",
            "--course",
            "MECH-4410",
            good.to_str().unwrap(),
        ],
    );
    assert!(String::from_utf8_lossy(&twice.stderr).contains("line 2: ana is already enrolled"));
    let bench = admin_ok(
        &db,
        &[
            "bench-token",
            "--course",
            "MECH-4410",
            "--team",
            "A",
            "--name",
            "PC 1",
        ],
    );
    assert!(ApiToken::parse(printed(&bench, "token")).is_ok());
    let list = admin_ok(&db, &["tokens", "list", "--course", "MECH-4410"]);
    assert!(list.contains("team A") && !list.contains(printed(&bench, "token")));
    let id = list.lines().nth(1).unwrap().split('\t').next().unwrap();
    admin_ok(&db, &["tokens", "revoke", id]);
    let listed = admin_ok(&db, &["tokens", "list"]);
    let revoked_at = listed.lines().nth(1).unwrap().rsplit('\t').next().unwrap();
    assert!(revoked_at.ends_with('Z'), "{listed}");
}

/// Every byte of the database file and its write-ahead log.
fn database_bytes(db: &Path) -> Vec<u8> {
    let mut bytes = std::fs::read(db).unwrap();
    if let Ok(wal) = std::fs::read(db.with_extension("db-wal")) {
        bytes.extend(wal);
    }
    bytes
}

fn contains(haystack: &[u8], needle: &str) -> bool {
    haystack
        .windows(needle.len())
        .any(|w| w == needle.as_bytes())
}

#[tokio::test]
async fn admin_secrets_never_reach_the_database_file() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("class.db");
    let out = init(&db);
    let stdout = String::from_utf8(out.stdout).unwrap();
    let token = printed(&stdout, "token").to_string();
    let link = printed(&stdout, "link")
        .rsplit('=')
        .next()
        .unwrap()
        .to_string();
    admin_ok(
        &db,
        &[
            "add-person",
            "--course",
            "MECH-4410",
            "--username",
            "ana",
            "--name",
            "Ana",
            "--role",
            "student",
            "--team",
            "A",
        ],
    );
    let bench = admin_ok(
        &db,
        &[
            "bench-token",
            "--course",
            "MECH-4410",
            "--team",
            "A",
            "--name",
            "PC",
        ],
    );
    let bench = printed(&bench, "token").to_string();
    let password = "a secret password 4410";
    let store = Store::open(db.to_str().unwrap()).await.unwrap();
    let secret = Secret::parse(&link).expect("a link secret");
    let phc = hash_password(password).unwrap();
    store
        .consume_password_link(&secret.sha256_hex(), &phc)
        .await
        .unwrap();
    let bytes = database_bytes(&db);
    for plain in [token.as_str(), bench.as_str(), link.as_str(), password] {
        assert!(!contains(&bytes, plain), "{plain} is in the database");
    }
    store.close().await;
    let bytes = database_bytes(&db);
    for plain in [token.as_str(), bench.as_str(), link.as_str(), password] {
        assert!(!contains(&bytes, plain), "{plain} is in the database");
    }
}
