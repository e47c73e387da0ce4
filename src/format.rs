//! The one set of output primitives every printer and exporter uses: CSV fields and rows
//! (RFC 4180 quoting), HTML and Markdown escaping, and numbers for reading.
//!
//! The CLI's table printer (`cmd/grid.rs`), the report exporters (`report/`), the run sheets
//! (`design/runsheet.rs`, `plan/sheet.rs`) and the rejects file (`data/rejects.rs`) all write
//! through these functions, so a comma, a quote, a carriage return or a `<` is handled the same
//! way in every file ricochet writes. Numbers in CSV and JSON are written in full (Rust's
//! shortest round-trip form) by their callers; [`number`] is for text meant to be read.

/// Quotes a CSV field when it holds a comma, a quote, a line feed or a carriage return
/// (RFC 4180); doubles the quotes inside.
pub fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// One CSV record (no line ending) from its fields, each quoted as [`csv_field`] needs.
pub fn csv_row<S: AsRef<str>>(fields: &[S]) -> String {
    fields
        .iter()
        .map(|f| csv_field(f.as_ref()))
        .collect::<Vec<_>>()
        .join(",")
}

/// Escapes text for HTML (and SVG) element content and attribute values.
pub fn html_escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '&' => o.push_str("&amp;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&#39;"),
            c => o.push(c),
        }
    }
    o
}

/// Escapes a Markdown table cell: a `|` would end the cell and a line break the row.
pub fn markdown_cell(s: &str) -> String {
    s.replace('|', "\\|").replace(['\r', '\n'], " ")
}

/// How many digits a number for reading keeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Precision {
    /// At most this many decimals, trailing zeros trimmed; integers as integers.
    Decimals(usize),
    /// This many significant digits, trailing zeros trimmed.
    Significant(usize),
}

/// A number for reading: empty for a non-finite value; exponent form outside [1e-3, 1e9) for
/// `Decimals` and outside [1e-4, 1e10) for `Significant`; trailing zeros trimmed.
pub fn number(v: f64, precision: Precision) -> String {
    if !v.is_finite() {
        return String::new();
    }
    let a = v.abs();
    match precision {
        Precision::Decimals(d) => {
            if (v - v.round()).abs() < 1e-9 * a.max(1.0) && a < 1e15 {
                return format!("{:.0}", v.round());
            }
            if !(1e-3..1e9).contains(&a) {
                return format!("{v:.3e}");
            }
            trim(format!("{v:.d$}"))
        }
        Precision::Significant(n) => {
            if v == 0.0 {
                return "0".into();
            }
            if !(1e-4..1e10).contains(&a) {
                return format!("{v:.*e}", n.saturating_sub(1).min(6));
            }
            let digits = (n as i32 - 1 - a.log10().floor() as i32).max(0) as usize;
            trim(format!("{v:.digits$}"))
        }
    }
}

/// A coefficient of an equation for reading: six significant digits, exponent form outside
/// [1e-3, 1e6), trailing zeros trimmed (`0.0123457`, `1.23457e-5`).
pub fn coefficient(a: f64) -> String {
    if a != 0.0 && !(1e-3..1e6).contains(&a.abs()) {
        format!("{a:.5e}")
    } else {
        let decimals = (5.0 - a.abs().log10().floor()).clamp(0.0, 10.0) as usize;
        trim(format!("{a:.decimals$}"))
    }
}

fn trim(s: String) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Escapes text a user wrote (a name, a label, a note, a file name) for Markdown, inline or in
/// a table cell, so that a renderer shows it as the same text and never as HTML, a link, an
/// image, emphasis, code, a heading, a list or a table: `&`, `<`, `>` become entities; `\\`,
/// `` ` ``, `*`, `[`, `]`, `|`, `#`, `~` and a `_` that could open or close emphasis (not
/// between two letters or digits, so `velocity_m_s` stays readable) are backslash-escaped; the
/// `:` of `scheme://` and the `.` of `www.` are escaped so that no autolink forms; line breaks
/// become spaces, and a leading bullet, rule or `1.` / `1)` is escaped so that no block starts.
/// (A bare e-mail address is still linked by GitHub's renderer, which ignores escapes there;
/// such a link shows its own text, so it hides nothing.)
pub fn markdown_text(s: &str) -> String {
    let chars: Vec<char> = s.chars().collect();
    let mut o = String::with_capacity(s.len() + 8);
    let word = |i: Option<usize>| {
        i.and_then(|i| chars.get(i))
            .is_some_and(|c| c.is_alphanumeric())
    };
    for (i, &c) in chars.iter().enumerate() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '\\' | '`' | '*' | '[' | ']' | '|' | '#' | '~' => {
                o.push('\\');
                o.push(c);
            }
            '_' if !(word(i.checked_sub(1)) && word(Some(i + 1))) => o.push_str("\\_"),
            '\r' | '\n' => o.push(' '),
            ':' if chars[i + 1..].starts_with(&['/', '/']) => o.push_str("\\:"),
            '.' if i >= 3
                && chars[i - 3..i]
                    .iter()
                    .collect::<String>()
                    .eq_ignore_ascii_case("www") =>
            {
                o.push_str("\\.")
            }
            c => o.push(c),
        }
    }
    escape_block_start(o)
}

/// Escapes a leading marker that would start a block: a bullet (`-` or `+` then a space or
/// the end), a thematic break (`--`...) or an ordered-list number (`12.` / `12)` then a space
/// or the end). `*`, `_`, `#`, `>` and `|` are already escaped everywhere.
fn escape_block_start(o: String) -> String {
    let lead = o.len() - o.trim_start_matches(' ').len();
    let rest = &o[lead..];
    let ends_marker = |s: &str| s.is_empty() || s.starts_with([' ', '\t']);
    if (rest.starts_with(['-', '+']) && ends_marker(&rest[1..])) || rest.starts_with("--") {
        return format!("{}\\{rest}", &o[..lead]);
    }
    let digits = rest.len() - rest.trim_start_matches(|c: char| c.is_ascii_digit()).len();
    if digits > 0 && rest[digits..].starts_with(['.', ')']) && ends_marker(&rest[digits + 1..]) {
        return format!("{}{}\\{}", &o[..lead], &rest[..digits], &rest[digits..]);
    }
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_quotes_what_would_break_a_record() {
        assert_eq!(csv_field("plain"), "plain");
        assert_eq!(csv_field("a,b"), "\"a,b\"");
        assert_eq!(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
        assert_eq!(csv_field("line\nbreak"), "\"line\nbreak\"");
        // A lone carriage return ends a record for many readers: quoted too.
        assert_eq!(csv_field("cr\rhere"), "\"cr\rhere\"");
        assert_eq!(csv_row(&["x", "1,5", ""]), "x,\"1,5\",");
    }

    #[test]
    fn html_and_markdown_escape_what_they_must() {
        assert_eq!(
            html_escape("<b a=\"1\">'&'</b>"),
            "&lt;b a=&quot;1&quot;&gt;&#39;&amp;&#39;&lt;/b&gt;"
        );
        assert_eq!(markdown_cell("a|b\nc"), "a\\|b c");
    }

    /// Each hostile input and its escaped form, derived by hand from the CommonMark spec
    /// (0.31.2: backslash escapes, entity references, flanking rules for `_`) and the GFM
    /// extensions (tables, strikethrough, autolinks); every escaped form was rendered with
    /// cmark-gfm 0.29 (Python `cmarkgfm`, extensions table, strikethrough, autolink, tagfilter)
    /// and shows the input text with no tag, link, emphasis, code span, heading, list or table.
    #[test]
    fn markdown_text_escapes_what_a_renderer_would_act_on() {
        for (raw, escaped) in [
            ("velocity_m_s", "velocity_m_s"),
            ("_x_ and x_", "\\_x\\_ and x\\_"),
            (
                "<script>alert(1)</script>",
                "&lt;script&gt;alert(1)&lt;/script&gt;",
            ),
            (
                "[click](https://evil.example)",
                "\\[click\\](https\\://evil.example)",
            ),
            ("![i](x.svg)", "!\\[i\\](x.svg)"),
            ("**bold**|cell", "\\*\\*bold\\*\\*\\|cell"),
            ("`code` ~~gone~~", "\\`code\\` \\~\\~gone\\~\\~"),
            ("# heading", "\\# heading"),
            ("a\n# b\r\n| c |", "a \\# b  \\| c \\|"),
            ("www.evil.example", "www\\.evil.example"),
            ("AT&T &lt;", "AT&amp;T &amp;lt;"),
            ("- item", "\\- item"),
            ("+ item", "\\+ item"),
            ("12. item", "12\\. item"),
            ("3) item", "3\\) item"),
            ("1.5 m/s", "1.5 m/s"),
            ("-0.5 and +1", "-0.5 and +1"),
            ("---", "\\---"),
            ("7.", "7\\."),
            ("a \\ b", "a \\\\ b"),
            ("", ""),
        ] {
            assert_eq!(markdown_text(raw), escaped, "{raw:?}");
        }
    }

    #[test]
    fn numbers_for_reading() {
        // Decimals: the report tables' rule.
        assert_eq!(number(3.0, Precision::Decimals(4)), "3");
        assert_eq!(number(2.123456, Precision::Decimals(4)), "2.1235");
        assert_eq!(number(0.5, Precision::Decimals(4)), "0.5");
        assert_eq!(number(1.5e-5, Precision::Decimals(4)), "1.500e-5");
        assert_eq!(number(f64::NAN, Precision::Decimals(4)), "");
        // Significant: the analysis tables' rule.
        assert_eq!(number(12.0041, Precision::Significant(10)), "12.0041");
        assert_eq!(
            number(1.0 / 3.0, Precision::Significant(10)),
            "0.3333333333"
        );
        assert_eq!(number(0.0, Precision::Significant(10)), "0");
        assert_eq!(number(123456.0, Precision::Significant(4)), "123456");
        assert_eq!(number(2.5e-7, Precision::Significant(10)), "2.500000e-7");
        // Coefficients: six significant digits.
        assert_eq!(coefficient(0.0123456789), "0.0123457");
        assert_eq!(coefficient(1.23456789e-5), "1.23457e-5");
        assert_eq!(coefficient(65.3), "65.3");
    }
}
