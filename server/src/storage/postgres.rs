//! Scenes, revisions, edit-key hashes, fragment metadata and the analysis cache index in
//! PostgreSQL: the scene store of several servers (`pharos serve --database postgres://…`).
//!
//! - The same tables as [`super::sqlite`]; the schema version is the highest row of
//!   `pharos_schema`. [`PgStore::open`] applies the migrations the database lacks, in one
//!   transaction holding an advisory lock, so servers started together migrate once, in turn.
//! - An update is one transaction that locks the scene's row (`SELECT … FOR UPDATE`), checks
//!   the key and that the caller's base is the head, inserts revision `head + 1` and moves the
//!   head. Two servers updating the same scene from the same base: the second waits for the
//!   first's lock, then reads the new head and answers stale (409). The primary key
//!   `(scene_id, revision)` would refuse a second revision `head + 1` even without the lock.
//! - Connections come from a pool (deadpool-postgres, 16 per server), made without TLS: run
//!   the database on the servers' private network, or behind a TLS tunnel; a URL asking for TLS
//!   (`sslmode=require`) is refused at start rather than silently downgraded.
//! - Nothing is cached in the process: whatever server answers reads the database.
use super::remote::block_on;
use super::{
    now_ms, AnalysisEntry, FragmentMeta, RevisionInfo, SceneStore, StoreError, StoreResult,
    StoredScene, Update,
};
use deadpool_postgres::{Manager, ManagerConfig, Pool, RecyclingMethod, Runtime};
use std::time::Duration;
use tokio_postgres::config::SslMode;
use tokio_postgres::{NoTls, Row};

/// `MIGRATIONS[i]` takes the schema from version `i` to `i + 1`.
const MIGRATIONS: [&str; 2] = [
    "CREATE TABLE fragments (
        hash        TEXT PRIMARY KEY,
        bytes       BIGINT NOT NULL,
        points      BIGINT NOT NULL,
        has_color   BOOLEAN NOT NULL,
        has_normals BOOLEAN NOT NULL,
        created_ms  BIGINT NOT NULL
    );
    CREATE TABLE scenes (
        id          TEXT PRIMARY KEY,
        key_hash    BYTEA NOT NULL,
        head        BIGINT NOT NULL,
        created_ms  BIGINT NOT NULL,
        updated_ms  BIGINT NOT NULL
    );
    CREATE TABLE revisions (
        scene_id    TEXT NOT NULL REFERENCES scenes(id),
        revision    BIGINT NOT NULL,
        doc         TEXT NOT NULL,
        created_ms  BIGINT NOT NULL,
        PRIMARY KEY (scene_id, revision)
    );",
    "CREATE TABLE analysis (
        key         TEXT PRIMARY KEY,
        fragment    TEXT NOT NULL,
        scales      TEXT NOT NULL,
        points      BIGINT NOT NULL,
        bytes       BIGINT NOT NULL,
        created_ms  BIGINT NOT NULL
    );",
];

/// The advisory lock held while migrating ("PHAROS" in ASCII).
const MIGRATION_LOCK: i64 = 0x5048_4152_4f53;

/// Connections per server.
const POOL_SIZE: usize = 16;

pub struct PgStore {
    pool: Pool,
    /// The URL without its password, for messages.
    shown: String,
}

fn pg(e: tokio_postgres::Error) -> StoreError {
    StoreError::Internal(match e.as_db_error() {
        Some(db) => format!("PostgreSQL: {} ({})", db.message(), db.code().code()),
        None => match std::error::Error::source(&e) {
            Some(s) => format!("PostgreSQL: {e}: {s}"),
            None => format!("PostgreSQL: {e}"),
        },
    })
}

fn pool_error(e: deadpool_postgres::PoolError) -> StoreError {
    match e {
        deadpool_postgres::PoolError::Backend(e) => pg(e),
        e => StoreError::Internal(format!("PostgreSQL connection pool: {e}")),
    }
}

/// Revision `revision` of scene `id`, inside the caller's transaction.
async fn insert_revision(
    tx: &tokio_postgres::Transaction<'_>,
    id: &str,
    revision: i64,
    doc: &str,
    now: i64,
) -> StoreResult<()> {
    tx.execute(
        "INSERT INTO revisions (scene_id, revision, doc, created_ms) VALUES ($1, $2, $3, $4)",
        &[&id, &revision, &doc, &now],
    )
    .await
    .map(|_| ())
    .map_err(pg)
}

fn scene_of(r: &Row) -> StoredScene {
    StoredScene { revision: r.get::<_, i64>(0) as u64, created_ms: r.get(1), doc: r.get(2) }
}

/// `postgres://user:secret@host/db` → `postgres://user@host/db` (never a password in a log).
fn without_password(url: &str) -> String {
    match url::Url::parse(url) {
        Ok(mut u) => {
            let _ = u.set_password(None);
            u.to_string()
        }
        Err(_) => "the PostgreSQL URL".to_string(),
    }
}

impl PgStore {
    /// Connects to `url` (`postgres://USER[:PASSWORD]@HOST[:PORT]/DB`; `PGPASSWORD` when the
    /// URL has no password), checks that the server answers and brings the schema up to date.
    /// Every failure says which: a malformed URL, an unreachable host, a refused login, a
    /// missing database, a schema newer than this server.
    pub fn open(url: &str) -> StoreResult<PgStore> {
        let shown = without_password(url);
        let mut config: tokio_postgres::Config =
            url.parse().map_err(|e| StoreError::Internal(format!("database URL {shown}: {e}")))?;
        if config.get_password().is_none() {
            if let Ok(p) = std::env::var("PGPASSWORD") {
                config.password(p);
            }
        }
        if config.get_ssl_mode() == SslMode::Require {
            return Err(StoreError::Internal(format!(
                "{shown}: sslmode=require is not supported (connections are made without TLS: \
                 keep the database on the servers' private network or behind a TLS tunnel)"
            )));
        }
        if config.get_connect_timeout().is_none() {
            config.connect_timeout(Duration::from_secs(10));
        }
        config.application_name("pharos");
        let manager = Manager::from_config(
            config,
            NoTls,
            ManagerConfig { recycling_method: RecyclingMethod::Fast },
        );
        let pool = Pool::builder(manager)
            .max_size(POOL_SIZE)
            .runtime(Runtime::Tokio1)
            .wait_timeout(Some(Duration::from_secs(30)))
            .create_timeout(Some(Duration::from_secs(15)))
            .build()
            .map_err(|e| StoreError::Internal(format!("PostgreSQL connection pool: {e}")))?;
        let store = PgStore { pool, shown };
        block_on(store.migrate()).map_err(|e| match e {
            StoreError::Internal(m) => StoreError::Internal(format!("{}: {m}", store.shown)),
            e => e,
        })?;
        Ok(store)
    }

    async fn migrate(&self) -> StoreResult<()> {
        let mut client = self.pool.get().await.map_err(pool_error)?;
        let tx = client.transaction().await.map_err(pg)?;
        tx.execute("SELECT pg_advisory_xact_lock($1)", &[&MIGRATION_LOCK]).await.map_err(pg)?;
        tx.batch_execute("CREATE TABLE IF NOT EXISTS pharos_schema (version INTEGER NOT NULL)")
            .await
            .map_err(pg)?;
        let row = tx
            .query_one("SELECT coalesce(max(version), 0) FROM pharos_schema", &[])
            .await
            .map_err(pg)?;
        let version: i32 = row.get(0);
        if version < 0 || version as usize > MIGRATIONS.len() {
            return Err(StoreError::Internal(format!(
                "schema version {version} is newer than this server"
            )));
        }
        for (i, sql) in MIGRATIONS.iter().enumerate().skip(version as usize) {
            tx.batch_execute(sql).await.map_err(pg)?;
            let next = i as i32 + 1;
            tx.execute("INSERT INTO pharos_schema (version) VALUES ($1)", &[&next])
                .await
                .map_err(pg)?;
        }
        tx.commit().await.map_err(pg)
    }

    /// The schema version (the number of migrations applied).
    pub fn schema_version(&self) -> StoreResult<i32> {
        block_on(async {
            let client = self.pool.get().await.map_err(pool_error)?;
            let row = client
                .query_one("SELECT coalesce(max(version), 0) FROM pharos_schema", &[])
                .await
                .map_err(pg)?;
            Ok(row.get(0))
        })
    }

    /// One statement with its parameters, at most one row back.
    fn query_opt(
        &self,
        sql: &str,
        params: &[&(dyn tokio_postgres::types::ToSql + Sync)],
    ) -> StoreResult<Option<Row>> {
        block_on(async {
            let client = self.pool.get().await.map_err(pool_error)?;
            let stmt = client.prepare_cached(sql).await.map_err(pg)?;
            client.query_opt(&stmt, params).await.map_err(pg)
        })
    }

    fn execute(
        &self,
        sql: &str,
        params: &[&(dyn tokio_postgres::types::ToSql + Sync)],
    ) -> StoreResult<u64> {
        block_on(async {
            let client = self.pool.get().await.map_err(pool_error)?;
            let stmt = client.prepare_cached(sql).await.map_err(pg)?;
            client.execute(&stmt, params).await.map_err(pg)
        })
    }
}

impl SceneStore for PgStore {
    fn put_fragment(&self, m: &FragmentMeta) -> StoreResult<()> {
        self.execute(
            "INSERT INTO fragments (hash, bytes, points, has_color, has_normals, created_ms) \
             VALUES ($1, $2, $3, $4, $5, $6) ON CONFLICT (hash) DO NOTHING",
            &[
                &m.hash,
                &(m.bytes as i64),
                &(m.points as i64),
                &m.has_color,
                &m.has_normals,
                &now_ms(),
            ],
        )?;
        Ok(())
    }

    fn fragment(&self, hash: &str) -> StoreResult<Option<FragmentMeta>> {
        let row = self.query_opt(
            "SELECT bytes, points, has_color, has_normals FROM fragments WHERE hash = $1",
            &[&hash],
        )?;
        Ok(row.map(|r| FragmentMeta {
            hash: hash.to_string(),
            bytes: r.get::<_, i64>(0) as u64,
            points: r.get::<_, i64>(1) as u64,
            has_color: r.get(2),
            has_normals: r.get(3),
        }))
    }

    fn create(&self, id: &str, key_hash: &[u8; 32], doc: &str) -> StoreResult<()> {
        block_on(async {
            let mut client = self.pool.get().await.map_err(pool_error)?;
            let tx = client.transaction().await.map_err(pg)?;
            let now = now_ms();
            let key: &[u8] = key_hash;
            tx.execute(
                "INSERT INTO scenes (id, key_hash, head, created_ms, updated_ms) VALUES ($1, $2, 1, $3, $3)",
                &[&id, &key, &now],
            )
            .await
            .map_err(pg)?;
            insert_revision(&tx, id, 1, doc, now).await?;
            tx.commit().await.map_err(pg)
        })
    }

    fn get(&self, id: &str, revision: Option<u64>) -> StoreResult<Option<StoredScene>> {
        let row = match revision {
            None => self.query_opt(
                "SELECT r.revision, r.created_ms, r.doc FROM scenes s JOIN revisions r \
                 ON r.scene_id = s.id AND r.revision = s.head WHERE s.id = $1",
                &[&id],
            )?,
            Some(n) => self.query_opt(
                "SELECT revision, created_ms, doc FROM revisions WHERE scene_id = $1 AND revision = $2",
                &[&id, &(n.min(i64::MAX as u64) as i64)],
            )?,
        };
        Ok(row.as_ref().map(scene_of))
    }

    fn key_matches(&self, id: &str, key_hash: &[u8; 32]) -> StoreResult<Option<bool>> {
        let row = self.query_opt("SELECT key_hash FROM scenes WHERE id = $1", &[&id])?;
        Ok(row.map(|r| crate::ids::constant_time_eq(r.get::<_, &[u8]>(0), key_hash)))
    }

    fn update(&self, id: &str, key_hash: &[u8; 32], base: u64, doc: &str) -> StoreResult<Update> {
        block_on(async {
            let mut client = self.pool.get().await.map_err(pool_error)?;
            let tx = client.transaction().await.map_err(pg)?;
            // The row lock: a concurrent update of this scene, on any server, waits here until
            // this transaction ends, then sees its head.
            let row = tx
                .query_opt("SELECT key_hash, head FROM scenes WHERE id = $1 FOR UPDATE", &[&id])
                .await
                .map_err(pg)?;
            let Some(row) = row else { return Ok(Update::NotFound) };
            if !crate::ids::constant_time_eq(row.get::<_, &[u8]>(0), key_hash) {
                return Ok(Update::Forbidden);
            }
            let head: i64 = row.get(1);
            if base != head as u64 {
                let current = tx
                    .query_one(
                        "SELECT revision, created_ms, doc FROM revisions WHERE scene_id = $1 AND revision = $2",
                        &[&id, &head],
                    )
                    .await
                    .map_err(pg)?;
                return Ok(Update::Stale(scene_of(&current)));
            }
            let next = head + 1;
            let now = now_ms();
            insert_revision(&tx, id, next, doc, now).await?;
            tx.execute(
                "UPDATE scenes SET head = $2, updated_ms = $3 WHERE id = $1",
                &[&id, &next, &now],
            )
            .await
            .map_err(pg)?;
            tx.commit().await.map_err(pg)?;
            Ok(Update::Stored(next as u64))
        })
    }

    fn revisions(&self, id: &str) -> StoreResult<Option<Vec<RevisionInfo>>> {
        block_on(async {
            let client = self.pool.get().await.map_err(pool_error)?;
            let exists =
                client.query_opt("SELECT 1 FROM scenes WHERE id = $1", &[&id]).await.map_err(pg)?;
            if exists.is_none() {
                return Ok(None);
            }
            let rows = client
                .query(
                    "SELECT revision, created_ms, octet_length(doc)::BIGINT FROM revisions \
                     WHERE scene_id = $1 ORDER BY revision",
                    &[&id],
                )
                .await
                .map_err(pg)?;
            Ok(Some(
                rows.iter()
                    .map(|r| RevisionInfo {
                        revision: r.get::<_, i64>(0) as u64,
                        created_ms: r.get(1),
                        bytes: r.get::<_, i64>(2) as u64,
                    })
                    .collect(),
            ))
        })
    }

    fn analysis(&self, key: &str) -> StoreResult<Option<AnalysisEntry>> {
        let row = self.query_opt(
            "SELECT fragment, scales, points, bytes FROM analysis WHERE key = $1",
            &[&key],
        )?;
        Ok(row.map(|r| AnalysisEntry {
            key: key.to_string(),
            fragment: r.get(0),
            scales: r.get(1),
            points: r.get::<_, i64>(2) as u64,
            bytes: r.get::<_, i64>(3) as u64,
        }))
    }

    fn put_analysis(&self, e: &AnalysisEntry) -> StoreResult<()> {
        self.execute(
            "INSERT INTO analysis (key, fragment, scales, points, bytes, created_ms) \
             VALUES ($1, $2, $3, $4, $5, $6) ON CONFLICT (key) DO NOTHING",
            &[&e.key, &e.fragment, &e.scales, &(e.points as i64), &(e.bytes as i64), &now_ms()],
        )?;
        Ok(())
    }

    fn kind(&self) -> &'static str {
        "postgresql"
    }
}
