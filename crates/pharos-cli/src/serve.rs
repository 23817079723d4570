//! `pharos serve`: hosts the built web app and the scenes API over HTTP.
//! All the work is in the `pharos-server` crate; this module only maps options to its Config.
use crate::error::{CliError, CliResult};
use std::net::{IpAddr, SocketAddr};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// TCP port (0: any free port, printed at start).
    #[arg(long, default_value_t = 8080)]
    pub port: u16,
    /// Address to listen on (0.0.0.0 to accept other machines).
    #[arg(long, default_value = "127.0.0.1")]
    pub host: IpAddr,
    /// Folder of the built app (must hold index.html), relative to the current directory.
    #[arg(long, default_value = "web/dist")]
    pub dist: PathBuf,
    /// Folder of the stored fragments and scenes (created if missing): pharos.sqlite, blobs/, tmp/.
    #[arg(long, default_value = "data")]
    pub data: PathBuf,
    /// Largest fragment upload, in bytes or with a unit (KiB, MiB, GiB).
    #[arg(long, default_value = "512MiB", value_parser = parse_size)]
    pub max_upload: u64,
    /// Largest scene document, in bytes or with a unit.
    #[arg(long, default_value = "16MiB", value_parser = parse_size)]
    pub max_scene: u64,
    /// API requests worked on at once (each holds a blocking thread while it runs); more wait
    /// their turn. Connections are not limited: idle keep-alive ones cost no thread.
    #[arg(long, default_value_t = 256, alias = "workers")]
    pub max_connections: usize,
    /// No line per request on stdout (warnings still go to stderr).
    #[arg(long)]
    pub quiet: bool,
}

/// `1048576`, `64KiB`, `512MiB`, `2GiB` (also KB/MB/GB as powers of 1000).
fn parse_size(s: &str) -> Result<u64, String> {
    let t = s.trim();
    let split = t.find(|c: char| !c.is_ascii_digit()).unwrap_or(t.len());
    let (num, unit) = t.split_at(split);
    let n: u64 = num.parse().map_err(|_| format!("{s:?} is not a size (e.g. 512MiB)"))?;
    let mult: u64 = match unit.trim().to_ascii_lowercase().as_str() {
        "" | "b" => 1,
        "k" | "kib" => 1 << 10,
        "m" | "mib" => 1 << 20,
        "g" | "gib" => 1 << 30,
        "kb" => 1_000,
        "mb" => 1_000_000,
        "gb" => 1_000_000_000,
        u => return Err(format!("unknown size unit {u:?} (KiB, MiB, GiB)")),
    };
    n.checked_mul(mult).ok_or_else(|| format!("{s:?} is too large"))
}

pub fn run(a: Args) -> CliResult {
    let mut config =
        pharos_server::Config::new(&a.dist, SocketAddr::new(a.host, a.port)).with_data(&a.data);
    config.max_connections = a.max_connections;
    config.limits.max_upload = a.max_upload;
    config.limits.max_scene = a.max_scene;
    config.log = !a.quiet;
    init_logging(a.quiet);
    let server =
        pharos_server::Server::bind(&config).map_err(|e| CliError::input(format!("serve: {e}")))?;
    let addr = server.local_addr();
    let host =
        if addr.ip().is_loopback() { "localhost".to_string() } else { addr.ip().to_string() };
    println!(
        "pharos: serving {} on http://{host}:{}/ with data in {} (Ctrl-C stops)",
        a.dist.display(),
        addr.port(),
        a.data.display()
    );
    server.run().map_err(|e| CliError::internal(format!("serve: {e}")))
}

/// One line per request on stdout through `tracing`; with `--quiet` only warnings, on stderr.
fn init_logging(quiet: bool) {
    let builder = tracing_subscriber::fmt().with_target(false).with_ansi(false);
    let _ = if quiet {
        builder.with_max_level(tracing::Level::WARN).with_writer(std::io::stderr).try_init()
    } else {
        builder.with_max_level(tracing::Level::INFO).with_writer(std::io::stdout).try_init()
    };
}

#[cfg(test)]
mod tests {
    use super::parse_size;

    #[test]
    fn sizes_with_units() {
        assert_eq!(parse_size("1024"), Ok(1024));
        assert_eq!(parse_size("512MiB"), Ok(512 << 20));
        assert_eq!(parse_size("2GiB"), Ok(2 << 30));
        assert_eq!(parse_size("10kb"), Ok(10_000));
        assert!(parse_size("ten").is_err());
        assert!(parse_size("5XB").is_err());
    }
}
