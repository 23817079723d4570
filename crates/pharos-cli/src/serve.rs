//! `pharos serve`: hosts the built web app and the scenes API over HTTP, and over HTTPS with
//! `--https` (a local certificate authority in the data folder) or `--tls-cert` / `--tls-key`.
//! All the work is in the `pharos-server` crate; this module only maps options to its Config
//! and prints where to connect.
use crate::error::{CliError, CliResult};
use pharos_server::connect::{qr_terminal, Connect};
use pharos_server::tls;
use std::net::{IpAddr, Ipv4Addr, Ipv6Addr, SocketAddr};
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
    /// Keep scenes in PostgreSQL instead of DATA/pharos.sqlite:
    /// postgres://USER[:PASSWORD]@HOST[:PORT]/DATABASE (PGPASSWORD also read). Several servers
    /// may share one database.
    #[arg(long, value_name = "URL")]
    pub database: Option<String>,
    /// Keep fragments in an S3-compatible bucket instead of DATA/blobs: s3://BUCKET/PREFIX,
    /// endpoint and credentials from AWS_ENDPOINT_URL, AWS_ACCESS_KEY_ID,
    /// AWS_SECRET_ACCESS_KEY, AWS_REGION (AWS_ALLOW_HTTP=true for plain HTTP).
    #[arg(long, value_name = "URL")]
    pub blobs: Option<String>,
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
    /// Also serve HTTPS, on every interface, with a local certificate authority made in
    /// DATA/tls on first use (a tablet trusts it once: /connect explains how).
    #[arg(long)]
    pub https: bool,
    /// Port of HTTPS (0: any free port).
    #[arg(long, default_value_t = 8443)]
    pub https_port: u16,
    /// Serve HTTPS with this certificate chain (PEM) instead of the local authority's.
    #[arg(long, requires = "tls_key")]
    pub tls_cert: Option<PathBuf>,
    /// The private key (PEM) of --tls-cert.
    #[arg(long, requires = "tls_cert")]
    pub tls_key: Option<PathBuf>,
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
    config.storage = pharos_server::storage::select::StorageUrls {
        database: a.database.clone(),
        blobs: a.blobs.clone(),
    };
    config.max_connections = a.max_connections;
    config.limits.max_upload = a.max_upload;
    config.limits.max_scene = a.max_scene;
    config.log = !a.quiet;
    init_logging(a.quiet);
    let fail = |e: std::io::Error| CliError::input(format!("serve: {e}"));
    let mut local = None;
    if a.https || a.tls_cert.is_some() {
        let (server_config, ca_pem, names) = match (&a.tls_cert, &a.tls_key) {
            (Some(cert), Some(key)) => {
                (tls::server_config_from_files(cert, key).map_err(fail)?, None, tls::local_names())
            }
            _ => {
                let certs =
                    tls::local_certs(&a.data.join("tls"), &tls::local_names()).map_err(fail)?;
                let c = tls::server_config(certs.cert_pem.as_bytes(), certs.key_pem.as_bytes())
                    .map_err(fail)?;
                local = Some(certs.what);
                (c, Some(certs.ca_pem), certs.names)
            }
        };
        // --https: every interface (IPv6 and, dual-stack, IPv4); --tls-cert alone: --host.
        let ip = if a.https { all_interfaces() } else { a.host };
        let port = match a.https_port {
            // Any free port, chosen now so that the /connect page can name it.
            0 => std::net::TcpListener::bind((ip, 0))
                .and_then(|l| l.local_addr())
                .map_err(fail)?
                .port(),
            p => p,
        };
        let addr = SocketAddr::new(ip, port);
        config.tls = Some(pharos_server::TlsListen { addr, config: server_config });
        config.connect = Some(Connect { ca_pem, urls: https_urls(&names, port) });
    }
    let server = pharos_server::Server::bind(&config).map_err(fail)?;
    let addr = server.local_addr();
    let host = if addr.ip().is_loopback() || addr.ip().is_unspecified() {
        "localhost".to_string()
    } else {
        addr.ip().to_string()
    };
    say(format!(
        "pharos: serving {} on http://{host}:{}/ with data in {} (Ctrl-C stops)",
        a.dist.display(),
        addr.port(),
        a.data.display()
    ));
    if a.database.is_some() || a.blobs.is_some() {
        let scenes = match &a.database {
            // Never the password: the part after the last '@' (host, port, database).
            Some(url) => format!("PostgreSQL {}", url.rsplit('@').next().unwrap_or("")),
            None => a.data.join("pharos.sqlite").display().to_string(),
        };
        let blobs = a.blobs.clone().unwrap_or_else(|| a.data.join("blobs").display().to_string());
        say(format!("pharos: scenes in {scenes}, fragments in {blobs}"));
    }
    if let (Some(tls_addr), Some(connect)) = (server.tls_addr(), &config.connect) {
        say(format!("pharos: HTTPS on https://localhost:{}/", tls_addr.port()));
        for url in connect.urls.iter().filter(|u| !u.contains("//localhost:")) {
            say(format!("  {url}"));
        }
        if let Some(what) = local {
            say(format!(
                "pharos: local certificate authority {what} in {} (a tablet trusts it once; scan the code, or open {}connect)",
                a.data.join("tls").display(),
                connect.urls.first().map(String::as_str).unwrap_or("/")
            ));
        }
        if let Some(main) = connect.urls.first() {
            say(qr_terminal(&format!("{main}connect")));
        }
    }
    server.run().map_err(|e| CliError::internal(format!("serve: {e}")))
}

/// One line on stdout; a closed stdout (the reader went away after the first line) is not a
/// reason to stop serving, unlike `println!`, which panics.
fn say(line: String) {
    use std::io::Write;
    let _ = writeln!(std::io::stdout().lock(), "{line}");
}

/// The unspecified IPv6 address when this machine has IPv6 (dual-stack: IPv4 too), else IPv4's.
fn all_interfaces() -> IpAddr {
    match std::net::TcpListener::bind((Ipv6Addr::UNSPECIFIED, 0)) {
        Ok(_) => IpAddr::V6(Ipv6Addr::UNSPECIFIED),
        Err(_) => IpAddr::V4(Ipv4Addr::UNSPECIFIED),
    }
}

/// `https://NAME:PORT/` for every name, the tablet's likeliest first: a private IPv4 address,
/// other addresses, `HOST.local`, the host name, then loopback.
fn https_urls(names: &[String], port: u16) -> Vec<String> {
    let rank = |n: &String| match n.parse::<IpAddr>() {
        Ok(IpAddr::V4(ip)) if ip.is_private() => 0,
        Ok(ip) if ip.is_loopback() => 5,
        Ok(IpAddr::V4(_)) => 1,
        Ok(IpAddr::V6(_)) => 2,
        Err(_) if n == "localhost" => 5,
        Err(_) if n.ends_with(".local") => 3,
        Err(_) => 4,
    };
    let mut sorted: Vec<&String> = names.iter().collect();
    sorted.sort_by_key(|n| rank(n));
    sorted
        .into_iter()
        .map(|n| match n.parse::<IpAddr>() {
            Ok(IpAddr::V6(ip)) => format!("https://[{ip}]:{port}/"),
            _ => format!("https://{n}:{port}/"),
        })
        .collect()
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
