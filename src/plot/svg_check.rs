//! A small XML well-formedness checker for the SVG and HTML this crate writes: it checks that
//! tags nest and close, attributes are quoted, entities are known, and collects what a test or a
//! user wants to know (element counts, `<text>` contents, attribute values). It is not a general
//! XML parser (no DTDs, no namespaces resolution); it rejects what it does not understand.

use std::collections::BTreeMap;

/// What a well-formed document holds.
#[derive(Debug, Default, Clone)]
pub struct SvgSummary {
    /// Name of the root element.
    pub root: String,
    /// How many elements of each name.
    pub elements: BTreeMap<String, usize>,
    /// The text content of every `<text>` element, entities decoded.
    pub texts: Vec<String>,
    /// Every attribute value, as (element, attribute, value).
    pub attributes: Vec<(String, String, String)>,
    /// Every element with its own attributes, in document order.
    pub nodes: Vec<(String, Vec<(String, String)>)>,
}

impl SvgSummary {
    /// Count of elements of this name.
    pub fn count(&self, name: &str) -> usize {
        self.elements.get(name).copied().unwrap_or(0)
    }
    /// The attribute `key` of node `i`, as a number.
    pub fn num(&self, i: usize, key: &str) -> Option<f64> {
        self.nodes[i]
            .1
            .iter()
            .find(|(k, _)| k == key)
            .and_then(|(_, v)| v.trim_end_matches("px").parse().ok())
    }
    /// The smallest `font-size` of any `<text>` (px), if any text has one.
    pub fn min_font_px(&self) -> Option<f64> {
        (0..self.nodes.len())
            .filter(|&i| self.nodes[i].0 == "text")
            .filter_map(|i| self.num(i, "font-size"))
            .reduce(f64::min)
    }
    /// The drawn points of data-like elements (circle centres, polygon and polyline vertices).
    pub fn points(&self) -> Vec<(f64, f64)> {
        let mut out = Vec::new();
        for (i, (name, attrs)) in self.nodes.iter().enumerate() {
            match name.as_str() {
                "circle" => {
                    if let (Some(x), Some(y)) = (self.num(i, "cx"), self.num(i, "cy")) {
                        out.push((x, y));
                    }
                }
                "polygon" | "polyline" => {
                    let pts = attrs.iter().find(|(k, _)| k == "points").map(|(_, v)| v);
                    for pair in pts.into_iter().flat_map(|v| v.split_whitespace()) {
                        let mut it = pair.split(',').map(|c| c.parse::<f64>());
                        if let (Some(Ok(x)), Some(Ok(y))) = (it.next(), it.next()) {
                            out.push((x, y));
                        }
                    }
                }
                _ => {}
            }
        }
        out
    }
    /// The house legend's box (the pale rectangle with opacity 0.85): x, y, width, height.
    pub fn legend_box(&self) -> Option<[f64; 4]> {
        (0..self.nodes.len()).find_map(|i| {
            let (name, attrs) = &self.nodes[i];
            let pale = attrs.iter().any(|(k, v)| k == "opacity" && v == "0.85");
            (name == "rect" && pale).then(|| {
                [
                    self.num(i, "x").unwrap_or(0.0),
                    self.num(i, "y").unwrap_or(0.0),
                    self.num(i, "width").unwrap_or(0.0),
                    self.num(i, "height").unwrap_or(0.0),
                ]
            })
        })
    }
    /// Elements that can carry a plotted series (lines, paths, polygons, markers, bars).
    pub fn series_elements(&self) -> usize {
        ["polyline", "path", "polygon", "circle", "rect", "line"]
            .iter()
            .map(|n| self.count(n))
            .sum()
    }
}

/// Checks `doc` for well-formedness and summarises it; the error says where it went wrong.
pub fn check_svg(doc: &str) -> Result<SvgSummary, String> {
    let b = doc.as_bytes();
    let mut i = 0usize;
    let mut stack: Vec<String> = Vec::new();
    let mut summary = SvgSummary::default();
    let mut text_buf: Option<String> = None;
    let line_of = |pos: usize| doc[..pos.min(doc.len())].matches('\n').count() + 1;
    while i < b.len() {
        if b[i] != b'<' {
            let end = doc[i..].find('<').map(|k| i + k).unwrap_or(b.len());
            let raw = &doc[i..end];
            let decoded = decode_entities(raw).map_err(|e| format!("line {}: {e}", line_of(i)))?;
            if stack.is_empty() && !decoded.trim().is_empty() {
                return Err(format!(
                    "line {}: text outside the root element",
                    line_of(i)
                ));
            }
            if let Some(t) = text_buf.as_mut() {
                t.push_str(&decoded);
            }
            i = end;
            continue;
        }
        let rest = &doc[i..];
        if rest.starts_with("<?") {
            let end = rest
                .find("?>")
                .ok_or(format!("line {}: unclosed <?", line_of(i)))?;
            i += end + 2;
        } else if rest.starts_with("<!--") {
            let end = rest
                .find("-->")
                .ok_or(format!("line {}: unclosed comment", line_of(i)))?;
            i += end + 3;
        } else if rest.starts_with("<!DOCTYPE") || rest.starts_with("<!doctype") {
            let end = rest
                .find('>')
                .ok_or(format!("line {}: unclosed doctype", line_of(i)))?;
            i += end + 1;
        } else if rest.starts_with("<![CDATA[") {
            let end = rest
                .find("]]>")
                .ok_or(format!("line {}: unclosed CDATA", line_of(i)))?;
            i += end + 3;
        } else if let Some(after) = rest.strip_prefix("</") {
            let end = after
                .find('>')
                .ok_or(format!("line {}: unclosed end tag", line_of(i)))?;
            let name = after[..end].trim();
            match stack.pop() {
                Some(open) if open == name => {}
                Some(open) => {
                    return Err(format!("line {}: </{name}> closes <{open}>", line_of(i)))
                }
                None => {
                    return Err(format!(
                        "line {}: </{name}> without an open tag",
                        line_of(i)
                    ))
                }
            }
            if name == "text" {
                if let Some(t) = text_buf.take() {
                    summary.texts.push(t.trim().to_string());
                }
            }
            i += 2 + end + 1;
        } else {
            let (name, attrs, self_closing, len) =
                parse_start_tag(rest).map_err(|e| format!("line {}: {e}", line_of(i)))?;
            if stack.is_empty() {
                if !summary.root.is_empty() {
                    return Err(format!(
                        "line {}: a second root element <{name}>",
                        line_of(i)
                    ));
                }
                summary.root = name.clone();
            }
            *summary.elements.entry(name.clone()).or_insert(0) += 1;
            summary.nodes.push((name.clone(), attrs.clone()));
            for (k, v) in attrs {
                summary.attributes.push((name.clone(), k, v));
            }
            if !self_closing {
                if name == "text" {
                    text_buf = Some(String::new());
                }
                stack.push(name);
            } else if name == "text" {
                summary.texts.push(String::new());
            }
            i += len;
        }
    }
    if let Some(open) = stack.pop() {
        return Err(format!("<{open}> is never closed"));
    }
    if summary.root.is_empty() {
        return Err("no root element".to_string());
    }
    Ok(summary)
}

type StartTag = (String, Vec<(String, String)>, bool, usize);

fn parse_start_tag(s: &str) -> Result<StartTag, String> {
    let b = s.as_bytes();
    let mut i = 1;
    let name_start = i;
    while i < b.len() && !b[i].is_ascii_whitespace() && b[i] != b'>' && b[i] != b'/' {
        i += 1;
    }
    let name = s[name_start..i].to_string();
    if name.is_empty()
        || !name
            .chars()
            .all(|c| c.is_alphanumeric() || "-_:.".contains(c))
    {
        return Err(format!("bad element name {name:?}"));
    }
    let mut attrs = Vec::new();
    loop {
        while i < b.len() && b[i].is_ascii_whitespace() {
            i += 1;
        }
        if i >= b.len() {
            return Err(format!("<{name}> is not closed by '>'"));
        }
        if b[i] == b'>' {
            return Ok((name, attrs, false, i + 1));
        }
        if s[i..].starts_with("/>") {
            return Ok((name, attrs, true, i + 2));
        }
        let k0 = i;
        while i < b.len() && b[i] != b'=' && !b[i].is_ascii_whitespace() && b[i] != b'>' {
            i += 1;
        }
        let key = s[k0..i].to_string();
        if i >= b.len() || b[i] != b'=' {
            return Err(format!("attribute {key:?} of <{name}> has no value"));
        }
        i += 1;
        let quote = *b.get(i).ok_or("attribute value missing")?;
        if quote != b'"' && quote != b'\'' {
            return Err(format!("attribute {key:?} of <{name}> is not quoted"));
        }
        let v0 = i + 1;
        let len = s[v0..]
            .find(quote as char)
            .ok_or(format!("attribute {key:?} of <{name}> is not closed"))?;
        let raw = &s[v0..v0 + len];
        if raw.contains('<') {
            return Err(format!("attribute {key:?} of <{name}> holds '<'"));
        }
        attrs.push((key, decode_entities(raw)?));
        i = v0 + len + 1;
    }
}

fn decode_entities(raw: &str) -> Result<String, String> {
    let mut out = String::with_capacity(raw.len());
    let mut rest = raw;
    while let Some(p) = rest.find('&') {
        out.push_str(&rest[..p]);
        let after = &rest[p + 1..];
        let end = after.find(';').ok_or("'&' without ';'")?;
        let ent = &after[..end];
        let ch = match ent {
            "lt" => '<',
            "gt" => '>',
            "amp" => '&',
            "quot" => '"',
            "apos" => '\'',
            _ if ent.starts_with("#x") => u32::from_str_radix(&ent[2..], 16)
                .ok()
                .and_then(char::from_u32)
                .ok_or(format!("bad entity &{ent};"))?,
            _ if ent.starts_with('#') => ent[1..]
                .parse::<u32>()
                .ok()
                .and_then(char::from_u32)
                .ok_or(format!("bad entity &{ent};"))?,
            _ => return Err(format!("unknown entity &{ent};")),
        };
        out.push(ch);
        rest = &after[end + 1..];
    }
    out.push_str(rest);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accepts_nested_svg_and_collects_text() {
        let s =
            r#"<?xml version="1.0"?><svg a="1"><g><text x='2'>A &amp; B</text><rect/></g></svg>"#;
        let r = check_svg(s).unwrap();
        assert_eq!(r.root, "svg");
        assert_eq!(r.texts, vec!["A & B"]);
        assert_eq!(r.count("rect"), 1);
    }

    #[test]
    fn rejects_malformed_documents() {
        for bad in [
            "<svg><g></svg>",
            "<svg>",
            "<svg a=1></svg>",
            "<svg>&nbsp;</svg>",
            "<svg></svg><svg></svg>",
            "</svg>",
            "",
        ] {
            assert!(check_svg(bad).is_err(), "accepted {bad:?}");
        }
    }
}
