//! HTTPS: rustls server configurations from PEM files (`--tls-cert` / `--tls-key`), and the
//! local certificate authority of `pharos serve --https`.
//!
//! The local authority lives in `DATA/tls/`: `ca.crt` / `ca.key` (made once, valid 10 years)
//! and `server.crt` / `server.key`, signed by it, for the names in `server.names` (the host
//! name, `HOST.local`, `localhost`, 127.0.0.1, ::1 and every local interface address). Both
//! are reused on later starts; the server certificate is made again when the set of names
//! changed (another network) or it is older than 300 days (it is valid 397 days, the most
//! Apple's platforms accept for a TLS server certificate).
use rcgen::{
    BasicConstraints, CertificateParams, DistinguishedName, DnType, ExtendedKeyUsagePurpose, IsCa,
    Issuer, KeyPair, KeyUsagePurpose,
};
use rustls::pki_types::pem::PemObject;
use rustls::pki_types::{CertificateDer, PrivateKeyDer};
use std::fs;
use std::io;
use std::net::IpAddr;
use std::path::Path;
use std::sync::Arc;
use std::time::{Duration, SystemTime};

/// The rustls configuration of the HTTPS listener: HTTP/2 and HTTP/1.1 offered by ALPN.
pub fn server_config(cert_pem: &[u8], key_pem: &[u8]) -> io::Result<Arc<rustls::ServerConfig>> {
    let bad = |what: &str, e: &dyn std::fmt::Display| {
        io::Error::new(io::ErrorKind::InvalidData, format!("{what}: {e}"))
    };
    let certs: Vec<CertificateDer<'static>> = CertificateDer::pem_slice_iter(cert_pem)
        .collect::<Result<_, _>>()
        .map_err(|e| bad("certificate PEM", &e))?;
    if certs.is_empty() {
        return Err(bad("certificate PEM", &"no CERTIFICATE block"));
    }
    let key = PrivateKeyDer::from_pem_slice(key_pem).map_err(|e| bad("private key PEM", &e))?;
    // ring rather than aws-lc-rs: no C/CMake build on a fresh machine. Its provider has no
    // post-quantum key exchange (hence the deprecation), which a LAN tablet link can go without.
    #[allow(deprecated)]
    let provider = Arc::new(rustls::crypto::ring::default_provider());
    let mut config = rustls::ServerConfig::builder_with_provider(provider)
        .with_safe_default_protocol_versions()
        .map_err(|e| bad("TLS", &e))?
        .with_no_client_auth()
        .with_single_cert(certs, key)
        .map_err(|e| bad("certificate and key", &e))?;
    config.alpn_protocols = vec![b"h2".to_vec(), b"http/1.1".to_vec()];
    Ok(Arc::new(config))
}

/// `--tls-cert FILE --tls-key FILE`.
pub fn server_config_from_files(cert: &Path, key: &Path) -> io::Result<Arc<rustls::ServerConfig>> {
    let read = |p: &Path| {
        fs::read(p).map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", p.display())))
    };
    server_config(&read(cert)?, &read(key)?)
}

/// The names a tablet on the local network may use for this machine.
pub fn local_names() -> Vec<String> {
    let mut names = Vec::new();
    if let Some(host) = host_name() {
        names.push(format!("{host}.local"));
        names.push(host);
    }
    names.push("localhost".into());
    let mut ips: Vec<IpAddr> = vec!["127.0.0.1".parse().unwrap(), "::1".parse().unwrap()];
    for iface in if_addrs::get_if_addrs().unwrap_or_default() {
        let ip = iface.ip();
        // IPv6 link-local addresses need a zone, which no URL a tablet types carries.
        if !iface.is_link_local() && !ips.contains(&ip) {
            ips.push(ip);
        }
    }
    names.extend(ips.iter().map(IpAddr::to_string));
    names.dedup();
    names
}

fn host_name() -> Option<String> {
    let raw = fs::read_to_string("/proc/sys/kernel/hostname")
        .or_else(|_| fs::read_to_string("/etc/hostname"))
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())
        .or_else(|| std::env::var("COMPUTERNAME").ok())?;
    let h = raw.trim().to_ascii_lowercase();
    let ok =
        !h.is_empty() && h.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'.');
    (ok && h != "localhost").then_some(h)
}

/// The local authority and the server certificate `pharos serve --https` uses.
pub struct LocalCerts {
    pub ca_pem: String,
    pub cert_pem: String,
    pub key_pem: String,
    /// The names the server certificate is valid for.
    pub names: Vec<String>,
    /// What this start did: "created", "reused", or "renewed the server certificate".
    pub what: &'static str,
}

fn ca_params() -> CertificateParams {
    let mut p = CertificateParams::default();
    let mut dn = DistinguishedName::new();
    dn.push(DnType::CommonName, "Pharos local certificate authority");
    dn.push(DnType::OrganizationName, "Pharos");
    p.distinguished_name = dn;
    p.is_ca = IsCa::Ca(BasicConstraints::Constrained(0));
    p.key_usages = vec![KeyUsagePurpose::KeyCertSign, KeyUsagePurpose::CrlSign];
    let now = time_now();
    p.not_before = now - time::Duration::days(1);
    p.not_after = now + time::Duration::days(3650);
    p
}

fn time_now() -> time::OffsetDateTime {
    time::OffsetDateTime::now_utc()
}

fn rc(e: rcgen::Error) -> io::Error {
    io::Error::other(format!("certificate: {e}"))
}

fn write_private(path: &Path, text: &str) -> io::Result<()> {
    let tmp = path.with_extension("tmp");
    fs::write(&tmp, text)?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        fs::set_permissions(&tmp, fs::Permissions::from_mode(0o600))?;
    }
    fs::rename(&tmp, path)
}

/// Creates (first use) or reuses the authority and the server certificate under `dir`.
pub fn local_certs(dir: &Path, names: &[String]) -> io::Result<LocalCerts> {
    fs::create_dir_all(dir)
        .map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", dir.display())))?;
    let (ca_crt, ca_key) = (dir.join("ca.crt"), dir.join("ca.key"));
    let (srv_crt, srv_key, srv_names) =
        (dir.join("server.crt"), dir.join("server.key"), dir.join("server.names"));
    let mut what = "reused";
    let (ca_pem, ca_key_pair) = match (fs::read_to_string(&ca_crt), fs::read_to_string(&ca_key)) {
        (Ok(pem), Ok(key)) => (pem, KeyPair::from_pem(&key).map_err(rc)?),
        _ => {
            let key = KeyPair::generate().map_err(rc)?;
            let cert = ca_params().self_signed(&key).map_err(rc)?;
            write_private(&ca_key, &key.serialize_pem())?;
            fs::write(&ca_crt, cert.pem())?;
            // A new authority: any older server certificate is not its.
            let _ = fs::remove_file(&srv_crt);
            what = "created";
            (cert.pem(), key)
        }
    };
    let wanted = names.join("\n");
    let fresh = fs::metadata(&srv_crt)
        .and_then(|m| m.modified())
        .ok()
        .and_then(|t| SystemTime::now().duration_since(t).ok())
        .is_some_and(|age| age < Duration::from_secs(300 * 24 * 3600));
    let same_names = fs::read_to_string(&srv_names).is_ok_and(|n| n == wanted);
    if let (true, true, Ok(cert_pem), Ok(key_pem)) =
        (fresh, same_names, fs::read_to_string(&srv_crt), fs::read_to_string(&srv_key))
    {
        return Ok(LocalCerts { ca_pem, cert_pem, key_pem, names: names.to_vec(), what });
    }
    let issuer = Issuer::new(ca_params(), ca_key_pair);
    let mut p = CertificateParams::new(names.to_vec()).map_err(rc)?;
    let mut dn = DistinguishedName::new();
    dn.push(DnType::CommonName, names.first().cloned().unwrap_or_else(|| "localhost".into()));
    dn.push(DnType::OrganizationName, "Pharos");
    p.distinguished_name = dn;
    p.is_ca = IsCa::ExplicitNoCa;
    p.key_usages = vec![KeyUsagePurpose::DigitalSignature, KeyUsagePurpose::KeyEncipherment];
    p.extended_key_usages = vec![ExtendedKeyUsagePurpose::ServerAuth];
    p.use_authority_key_identifier_extension = true;
    let now = time_now();
    p.not_before = now - time::Duration::days(1);
    p.not_after = now + time::Duration::days(396);
    let key = KeyPair::generate().map_err(rc)?;
    let cert = p.signed_by(&key, &issuer).map_err(rc)?;
    write_private(&srv_key, &key.serialize_pem())?;
    fs::write(&srv_crt, cert.pem())?;
    fs::write(&srv_names, &wanted)?;
    if what == "reused" {
        what = "renewed the server certificate";
    }
    Ok(LocalCerts {
        ca_pem,
        cert_pem: cert.pem(),
        key_pem: key.serialize_pem(),
        names: names.to_vec(),
        what,
    })
}
