//! `GET /ca.crt` and `GET /connect` of `pharos serve --https`: the local authority's
//! certificate, and a page that says how a tablet trusts it (iPadOS, Android), with a QR code
//! of the app's https URL. The same QR code is printed in the terminal at start.
use qrcode::render::{svg, unicode};
use qrcode::QrCode;

/// What the two endpoints serve.
#[derive(Clone, Debug)]
pub struct Connect {
    /// The authority's certificate (PEM); `None` with `--tls-cert` (the operator's own).
    pub ca_pem: Option<String>,
    /// The app's https URLs, the one for the QR code first.
    pub urls: Vec<String>,
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// The QR code of `url` as an SVG element.
pub fn qr_svg(url: &str) -> String {
    match QrCode::new(url.as_bytes()) {
        Ok(code) => code
            .render::<svg::Color<'_>>()
            .min_dimensions(240, 240)
            .quiet_zone(true)
            .dark_color(svg::Color("#000000"))
            .light_color(svg::Color("#ffffff"))
            .build(),
        Err(_) => String::new(),
    }
}

/// The QR code of `url` in Unicode half blocks, for a terminal (light modules on dark).
pub fn qr_terminal(url: &str) -> String {
    match QrCode::new(url.as_bytes()) {
        Ok(code) => code
            .render::<unicode::Dense1x2>()
            .dark_color(unicode::Dense1x2::Light)
            .light_color(unicode::Dense1x2::Dark)
            .quiet_zone(true)
            .build(),
        Err(_) => String::new(),
    }
}

/// `/connect` on a server started without `--https`: how to turn it on.
pub fn without_https_page() -> String {
    r#"<!doctype html>
<html lang="en"><head><meta charset="utf-8"><meta name="viewport" content="width=device-width, initial-scale=1">
<title>Pharos on a tablet</title>
<style>body{font-family:system-ui,sans-serif;max-width:42rem;margin:1.5rem auto;padding:0 1rem;line-height:1.45}</style></head>
<body><h1>Pharos on a tablet</h1>
<p>A page opened as <code>http://</code> from another address is not a secure context: the
browser keeps offline use and WebGPU from it (sharing and reassembly still work).</p>
<p>This server runs without HTTPS. Stop it and start it again with</p>
<pre>pharos serve --https</pre>
<p>It then prints an <code>https://</code> address and a QR code; this page, opened there,
explains how the tablet trusts the laptop's certificate once.</p>
</body></html>
"#
    .to_string()
}

impl Connect {
    pub fn page(&self) -> String {
        let main = self.urls.first().map(String::as_str).unwrap_or("");
        let links: String = self
            .urls
            .iter()
            .map(|u| format!("<li><a href=\"{0}\">{0}</a></li>", escape(u)))
            .collect();
        let ca = if self.ca_pem.is_some() {
            r#"<h2>1. Trust this laptop's certificate (once per tablet)</h2>
<p><a class="button" href="/ca.crt" download="pharos-local-ca.crt">Download the certificate (ca.crt)</a></p>
<h3>iPad (iPadOS)</h3>
<ol>
<li>Open this page in <b>Safari</b> and tap <b>Download the certificate</b>; allow the download of the configuration profile.</li>
<li>Open <b>Settings</b>: tap <b>Profile Downloaded</b> (or <b>General &rarr; VPN &amp; Device Management</b>), choose <i>Pharos local certificate authority</i> and tap <b>Install</b>.</li>
<li>Go to <b>Settings &rarr; General &rarr; About &rarr; Certificate Trust Settings</b> and turn on full trust for <i>Pharos local certificate authority</i>.</li>
</ol>
<h3>Android</h3>
<ol>
<li>Tap <b>Download the certificate</b> in Chrome.</li>
<li>Open <b>Settings &rarr; Security &amp; privacy &rarr; More security settings &rarr; Encryption &amp; credentials &rarr; Install a certificate &rarr; CA certificate</b> (the path differs a little between makers), confirm <b>Install anyway</b> and choose <i>pharos-local-ca.crt</i> from Downloads.</li>
<li>Restart Chrome.</li>
</ol>
<p>The certificate only makes this laptop's Pharos trusted; it was made on this laptop and its key never leaves it.</p>
<h2>2. Open Pharos over HTTPS</h2>"#
        } else {
            "<h2>Open Pharos over HTTPS</h2>"
        };
        format!(
            r#"<!doctype html>
<html lang="en"><head><meta charset="utf-8"><meta name="viewport" content="width=device-width, initial-scale=1">
<title>Pharos on a tablet</title>
<style>body{{font-family:system-ui,sans-serif;max-width:42rem;margin:1.5rem auto;padding:0 1rem;line-height:1.45}}
.button{{display:inline-block;padding:.6rem 1rem;background:#1d4ed8;color:#fff;border-radius:.4rem;text-decoration:none}}
.qr svg{{width:240px;height:240px}}</style></head>
<body><h1>Pharos on a tablet</h1>
<p>The whole app (offline use, WebGPU, sharing) needs HTTPS on a tablet: a page opened as
<code>http://</code> from another address is not a secure context.</p>
{ca}
<p>Scan this code with the tablet's camera, or type the address:</p>
<p class="qr">{qr}</p>
<ul>{links}</ul>
<p>Then add it to the home screen: from then on Pharos opens even without a network.</p>
</body></html>
"#,
            qr = qr_svg(main),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_page_has_the_qr_code_and_escaped_links() {
        let c = Connect {
            ca_pem: Some("PEM".into()),
            urls: vec!["https://192.168.1.20:8443/".into(), "https://a<b:8443/".into()],
        };
        let page = c.page();
        assert!(page.contains("<svg"));
        assert!(page.contains("Certificate Trust Settings"));
        assert!(page.contains("https://a&lt;b:8443/"));
        assert!(!qr_terminal("https://192.168.1.20:8443/").is_empty());
    }
}
