//! The file references nothing outside itself.

use vfreport::{Report3Options, ReportOptions};

use crate::util::{Case, Case3};

/// Values of every `attr=` attribute in `html` (quoted or not).
fn attributes<'a>(html: &'a str, attr: &str) -> Vec<&'a str> {
    let lower = html.to_ascii_lowercase();
    let needle = format!("{attr}=");
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(k) = lower[from..].find(&needle) {
        let at = from + k;
        from = at + needle.len();
        // Only a real attribute: preceded by whitespace.
        if !html[..at].ends_with(|c: char| c.is_ascii_whitespace()) {
            continue;
        }
        let rest = &html[from..];
        let value = match rest.chars().next() {
            Some(q @ ('"' | '\'')) => rest[1..].split(q).next().unwrap_or(""),
            _ => rest
                .split(|c: char| c.is_ascii_whitespace() || c == '>')
                .next()
                .unwrap_or(""),
        };
        out.push(value);
    }
    out
}

#[test]
fn no_external_references() {
    let case = Case::new("glyphs_sans_clean.txt", 96, 24);
    assert_self_contained(&case.html(&ReportOptions::default()));
}

#[test]
fn the_3d_report_has_no_external_references() {
    let case = Case3::new("torus.stl", [12, 12, 6]);
    assert_self_contained(&case.html(&Report3Options::default()));
}

fn assert_self_contained(html: &str) {
    for attr in ["src", "href", "action", "srcset", "poster", "data"] {
        for v in attributes(html, attr) {
            let v = v.trim().to_ascii_lowercase();
            assert!(
                !(v.starts_with("http:")
                    || v.starts_with("https:")
                    || v.starts_with("//")
                    || v.starts_with("ftp:")),
                "{attr}={v}"
            );
        }
    }
    let lower = html.to_ascii_lowercase();
    for needle in [
        "<link",
        "<img",
        "<iframe",
        "<object",
        "<embed",
        "@import",
        "url(",
        "fetch(",
        "xmlhttprequest",
        "websocket",
        "eventsource",
        "sendbeacon",
        "import(",
        "<script src",
        "@font-face",
    ] {
        assert!(!lower.contains(needle), "the report contains {needle:?}");
    }
    // The only URL in the file is the SVG namespace name (an identifier, never fetched).
    let mut rest = lower.as_str();
    while let Some(k) = rest.find("http") {
        assert!(
            rest[k..].starts_with("http://www.w3.org/2000/svg"),
            "{}",
            &rest[k..(k + 60).min(rest.len())]
        );
        rest = &rest[k + 4..];
    }
    // Every <script> is closed once: no data or title text can close one early.
    assert_eq!(
        lower.matches("<script").count(),
        lower.matches("</script>").count()
    );
}

#[test]
fn title_text_cannot_inject_markup() {
    let mut case = Case::new("glyphs_sans_clean.txt", 48, 12);
    case.name = "</script><img src=https://example.invalid/x.png>".into();
    let html = case.html(&ReportOptions::default());
    assert!(!html.contains("<img"), "title not escaped");
    assert!(html.contains("&lt;/script&gt;&lt;img"));
    let data = vfreport::Embedded::from_html(&html).unwrap();
    assert!(data.meta.title.starts_with("</script><img"));
}
