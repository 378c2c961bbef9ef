//! The guided tour (`docs/tour.md`) quotes code next to `file:line` links; this test fails
//! when a linked line no longer contains the quoted code, and says where the code went.

use std::path::Path;

/// One "`code` ([path:line](../path#Lline))" in the tour.
#[derive(Debug)]
struct Quote {
    code: String,
    path: String,
    line: usize,
    url: String,
}

/// Every quote in `text`: a code span followed by ` ([` and a `path:line` link.
fn quotes(text: &str) -> Vec<Quote> {
    let mut found = Vec::new();
    for (at, _) in text.match_indices("` ([") {
        // A code span holds no backtick: it opens at the previous one.
        let Some(open) = text[..at].rfind('`') else {
            continue;
        };
        // Table cells escape `|` as `\|`; the source has the plain character.
        let code = text[open + 1..at].replace("\\|", "|");
        let rest = &text[at + 4..];
        let Some((label, rest)) = rest.split_once("](") else {
            continue;
        };
        let Some((url, _)) = rest.split_once(')') else {
            continue;
        };
        let Some((path, line)) = label.rsplit_once(':') else {
            continue;
        };
        found.push(Quote {
            code,
            path: path.to_string(),
            line: line.parse().unwrap_or(0),
            url: url.to_string(),
        });
    }
    found
}

#[test]
fn tour_links_point_at_the_quoted_code() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let tour = std::fs::read_to_string(root.join("docs/tour.md")).unwrap();
    let quotes = quotes(&tour);
    assert!(quotes.len() >= 40, "only {} quotes found", quotes.len());
    let mut stale = Vec::new();
    for quote in &quotes {
        assert_eq!(
            quote.url,
            format!("../{}#L{}", quote.path, quote.line),
            "link text and target disagree"
        );
        let source = std::fs::read_to_string(root.join(&quote.path))
            .unwrap_or_else(|e| panic!("{}: {e}", quote.path));
        let lines: Vec<&str> = source.lines().collect();
        let linked = lines.get(quote.line.wrapping_sub(1)).copied().unwrap_or("");
        if !linked.contains(&quote.code) {
            let now: Vec<usize> = (lines.iter().enumerate())
                .filter(|(_, l)| l.contains(&quote.code))
                .map(|(i, _)| i + 1)
                .collect();
            stale.push(format!(
                "{}:{} does not contain `{}` (found at lines {now:?})",
                quote.path, quote.line, quote.code
            ));
        }
    }
    assert!(
        stale.is_empty(),
        "stale links in docs/tour.md:\n{}",
        stale.join("\n")
    );
}

#[test]
fn pictures_in_the_docs_exist() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for (doc, dir) in [("docs/tour.md", "docs"), ("README.md", "")] {
        let text = std::fs::read_to_string(root.join(doc)).unwrap();
        for (at, _) in text.match_indices("](") {
            let target = &text[at + 2..];
            let target = &target[..target.find(')').unwrap_or(0)];
            if target.ends_with(".png") || target.ends_with(".svg") {
                let path = root.join(dir).join(target);
                assert!(path.exists(), "{doc}: {} is missing", path.display());
            }
        }
    }
}

#[test]
fn the_quote_parser_reads_a_table_cell() {
    let text = "| x | `a \\| b` ([src/lib.rs:3](../src/lib.rs#L3)) |";
    let found = quotes(text);
    assert_eq!(found.len(), 1);
    assert_eq!(found[0].code, "a | b");
    assert_eq!(found[0].line, 3);
}
