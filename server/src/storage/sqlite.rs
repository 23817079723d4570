//! Scenes, revisions and fragment metadata in one SQLite file (`DATA/pharos.sqlite`).
//!
//! - WAL journal with `synchronous=FULL`: a commit is on disk before it is answered, and
//!   readers never block the writer;
//! - every write is one transaction; an update takes the write lock first
//!   (`BEGIN IMMEDIATE`), then checks key and base revision, then inserts the revision and
//!   moves the head, so two concurrent updates from the same base cannot both succeed;
//! - revisions are never updated or deleted;
//! - the schema version is `PRAGMA user_version`; [`SqliteStore::open`] applies the
//!   migrations it lacks, in order, each in one transaction (1: fragments, scenes, revisions;
//!   2: the analysis cache index).
use super::{
    now_ms, AnalysisEntry, FragmentMeta, RevisionInfo, SceneStore, StoreError, StoreResult,
    StoredScene, Update,
};
use rusqlite::{params, Connection, OptionalExtension, TransactionBehavior};
use std::path::Path;
use std::sync::{Mutex, MutexGuard};

/// The migrations, in order: `MIGRATIONS[i]` takes the schema from version `i` to `i + 1`.
const MIGRATIONS: [&str; 2] = [V1, V2];

const V1: &str = "
CREATE TABLE fragments (
    hash        TEXT PRIMARY KEY,
    bytes       INTEGER NOT NULL,
    points      INTEGER NOT NULL,
    has_color   INTEGER NOT NULL,
    has_normals INTEGER NOT NULL,
    created_ms  INTEGER NOT NULL
) STRICT;
CREATE TABLE scenes (
    id          TEXT PRIMARY KEY,
    key_hash    BLOB NOT NULL,
    head        INTEGER NOT NULL,
    created_ms  INTEGER NOT NULL,
    updated_ms  INTEGER NOT NULL
) STRICT;
CREATE TABLE revisions (
    scene_id    TEXT NOT NULL REFERENCES scenes(id),
    revision    INTEGER NOT NULL,
    doc         TEXT NOT NULL,
    created_ms  INTEGER NOT NULL,
    PRIMARY KEY (scene_id, revision)
) STRICT;
";

const V2: &str = "
CREATE TABLE analysis (
    key         TEXT PRIMARY KEY,
    fragment    TEXT NOT NULL,
    scales      TEXT NOT NULL,
    points      INTEGER NOT NULL,
    bytes       INTEGER NOT NULL,
    created_ms  INTEGER NOT NULL
) STRICT;
";

pub struct SqliteStore {
    conn: Mutex<Connection>,
}

impl SqliteStore {
    pub fn open(path: &Path) -> StoreResult<SqliteStore> {
        let conn = Connection::open(path)?;
        conn.busy_timeout(std::time::Duration::from_secs(10))?;
        let mode: String = conn.query_row("PRAGMA journal_mode=WAL", [], |r| r.get(0))?;
        if !mode.eq_ignore_ascii_case("wal") {
            return Err(StoreError::Internal(format!(
                "{}: WAL journal refused ({mode})",
                path.display()
            )));
        }
        conn.execute_batch("PRAGMA synchronous=FULL; PRAGMA foreign_keys=ON;")?;
        let version: i64 = conn.query_row("PRAGMA user_version", [], |r| r.get(0))?;
        if version < 0 || version as usize > MIGRATIONS.len() {
            return Err(StoreError::Internal(format!(
                "{}: schema version {version} is newer than this server",
                path.display()
            )));
        }
        for (i, sql) in MIGRATIONS.iter().enumerate().skip(version as usize) {
            conn.execute_batch(&format!("BEGIN; {sql} PRAGMA user_version={}; COMMIT;", i + 1))?;
        }
        Ok(SqliteStore { conn: Mutex::new(conn) })
    }

    fn conn(&self) -> MutexGuard<'_, Connection> {
        // A panic while holding the lock leaves SQLite consistent (transactions roll back on drop).
        self.conn.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// `PRAGMA integrity_check`: "ok" when the file is sound.
    pub fn integrity_check(&self) -> StoreResult<String> {
        Ok(self.conn().query_row("PRAGMA integrity_check", [], |r| r.get(0))?)
    }
}

impl SceneStore for SqliteStore {
    fn put_fragment(&self, m: &FragmentMeta) -> StoreResult<()> {
        self.conn().execute(
            "INSERT OR IGNORE INTO fragments (hash, bytes, points, has_color, has_normals, created_ms) VALUES (?1, ?2, ?3, ?4, ?5, ?6)",
            params![m.hash, m.bytes as i64, m.points as i64, m.has_color as i64, m.has_normals as i64, now_ms()],
        )?;
        Ok(())
    }

    fn fragment(&self, hash: &str) -> StoreResult<Option<FragmentMeta>> {
        Ok(self
            .conn()
            .query_row(
                "SELECT bytes, points, has_color, has_normals FROM fragments WHERE hash = ?1",
                [hash],
                |r| {
                    Ok(FragmentMeta {
                        hash: hash.to_string(),
                        bytes: r.get::<_, i64>(0)? as u64,
                        points: r.get::<_, i64>(1)? as u64,
                        has_color: r.get::<_, i64>(2)? != 0,
                        has_normals: r.get::<_, i64>(3)? != 0,
                    })
                },
            )
            .optional()?)
    }

    fn create(&self, id: &str, key_hash: &[u8; 32], doc: &str) -> StoreResult<()> {
        let mut conn = self.conn();
        let tx = conn.transaction_with_behavior(TransactionBehavior::Immediate)?;
        let now = now_ms();
        tx.execute(
            "INSERT INTO scenes (id, key_hash, head, created_ms, updated_ms) VALUES (?1, ?2, 1, ?3, ?3)",
            params![id, &key_hash[..], now],
        )?;
        tx.execute(
            "INSERT INTO revisions (scene_id, revision, doc, created_ms) VALUES (?1, 1, ?2, ?3)",
            params![id, doc, now],
        )?;
        tx.commit()?;
        Ok(())
    }

    fn get(&self, id: &str, revision: Option<u64>) -> StoreResult<Option<StoredScene>> {
        let conn = self.conn();
        let row = match revision {
            None => conn
                .query_row(
                    "SELECT r.revision, r.created_ms, r.doc FROM scenes s JOIN revisions r ON r.scene_id = s.id AND r.revision = s.head WHERE s.id = ?1",
                    [id],
                    |r| Ok(StoredScene { revision: r.get::<_, i64>(0)? as u64, created_ms: r.get(1)?, doc: r.get(2)? }),
                )
                .optional()?,
            Some(n) => conn
                .query_row(
                    "SELECT revision, created_ms, doc FROM revisions WHERE scene_id = ?1 AND revision = ?2",
                    params![id, n as i64],
                    |r| Ok(StoredScene { revision: r.get::<_, i64>(0)? as u64, created_ms: r.get(1)?, doc: r.get(2)? }),
                )
                .optional()?,
        };
        Ok(row)
    }

    fn key_matches(&self, id: &str, key_hash: &[u8; 32]) -> StoreResult<Option<bool>> {
        let stored: Option<Vec<u8>> = self
            .conn()
            .query_row("SELECT key_hash FROM scenes WHERE id = ?1", [id], |r| r.get(0))
            .optional()?;
        Ok(stored.map(|k| crate::ids::constant_time_eq(&k, key_hash)))
    }

    fn update(&self, id: &str, key_hash: &[u8; 32], base: u64, doc: &str) -> StoreResult<Update> {
        let mut conn = self.conn();
        let tx = conn.transaction_with_behavior(TransactionBehavior::Immediate)?;
        let row: Option<(Vec<u8>, i64)> = tx
            .query_row("SELECT key_hash, head FROM scenes WHERE id = ?1", [id], |r| {
                Ok((r.get(0)?, r.get(1)?))
            })
            .optional()?;
        let Some((stored_key, head)) = row else { return Ok(Update::NotFound) };
        if !crate::ids::constant_time_eq(&stored_key, key_hash) {
            return Ok(Update::Forbidden);
        }
        let head = head as u64;
        if base != head {
            let current = tx.query_row(
                "SELECT revision, created_ms, doc FROM revisions WHERE scene_id = ?1 AND revision = ?2",
                params![id, head as i64],
                |r| Ok(StoredScene { revision: r.get::<_, i64>(0)? as u64, created_ms: r.get(1)?, doc: r.get(2)? }),
            )?;
            return Ok(Update::Stale(current));
        }
        let next = head + 1;
        let now = now_ms();
        tx.execute(
            "INSERT INTO revisions (scene_id, revision, doc, created_ms) VALUES (?1, ?2, ?3, ?4)",
            params![id, next as i64, doc, now],
        )?;
        tx.execute(
            "UPDATE scenes SET head = ?2, updated_ms = ?3 WHERE id = ?1",
            params![id, next as i64, now],
        )?;
        tx.commit()?;
        Ok(Update::Stored(next))
    }

    fn revisions(&self, id: &str) -> StoreResult<Option<Vec<RevisionInfo>>> {
        let conn = self.conn();
        let exists: Option<i64> = conn
            .query_row("SELECT head FROM scenes WHERE id = ?1", [id], |r| r.get(0))
            .optional()?;
        if exists.is_none() {
            return Ok(None);
        }
        let mut stmt =
            conn.prepare("SELECT revision, created_ms, length(CAST(doc AS BLOB)) FROM revisions WHERE scene_id = ?1 ORDER BY revision")?;
        let rows = stmt
            .query_map([id], |r| {
                Ok(RevisionInfo {
                    revision: r.get::<_, i64>(0)? as u64,
                    created_ms: r.get(1)?,
                    bytes: r.get::<_, i64>(2)? as u64,
                })
            })?
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Some(rows))
    }

    fn analysis(&self, key: &str) -> StoreResult<Option<AnalysisEntry>> {
        Ok(self
            .conn()
            .query_row(
                "SELECT fragment, scales, points, bytes FROM analysis WHERE key = ?1",
                [key],
                |r| {
                    Ok(AnalysisEntry {
                        key: key.to_string(),
                        fragment: r.get(0)?,
                        scales: r.get(1)?,
                        points: r.get::<_, i64>(2)? as u64,
                        bytes: r.get::<_, i64>(3)? as u64,
                    })
                },
            )
            .optional()?)
    }

    fn put_analysis(&self, e: &AnalysisEntry) -> StoreResult<()> {
        self.conn().execute(
            "INSERT OR IGNORE INTO analysis (key, fragment, scales, points, bytes, created_ms) VALUES (?1, ?2, ?3, ?4, ?5, ?6)",
            params![e.key, e.fragment, e.scales, e.points as i64, e.bytes as i64, now_ms()],
        )?;
        Ok(())
    }

    fn kind(&self) -> &'static str {
        "sqlite"
    }
}
