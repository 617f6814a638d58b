//! A small mutable XML element tree, enough for MJCF merging.

use std::fmt::Write as _;
use std::path::Path;

use crate::SceneError;

/// One XML element: tag, attributes in document order, child elements (text is dropped;
/// MJCF carries none that matters).
#[derive(Debug, Clone, PartialEq)]
pub struct Element {
    /// Tag name.
    pub tag: String,
    /// Attributes in order.
    pub attrs: Vec<(String, String)>,
    /// Child elements.
    pub children: Vec<Element>,
}

impl Element {
    /// A new element without attributes or children.
    pub fn new(tag: &str) -> Element {
        Element {
            tag: tag.to_string(),
            attrs: Vec::new(),
            children: Vec::new(),
        }
    }

    /// Builder-style attribute setter.
    pub fn with(mut self, key: &str, value: impl Into<String>) -> Element {
        self.set(key, value);
        self
    }

    /// Parses XML text.
    pub fn parse(text: &str, origin: &str) -> Result<Element, SceneError> {
        let doc = roxmltree::Document::parse(text).map_err(|e| SceneError::Xml {
            path: origin.to_string(),
            message: e.to_string(),
        })?;
        Ok(convert(doc.root_element()))
    }

    /// Reads and parses an XML file.
    pub fn read(path: &Path) -> Result<Element, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|e| SceneError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Element::parse(&text, &path.display().to_string())
    }

    /// An attribute's value.
    pub fn get(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// Sets (or replaces) an attribute, keeping its position if it existed.
    pub fn set(&mut self, key: &str, value: impl Into<String>) {
        let value = value.into();
        if let Some(slot) = self.attrs.iter_mut().find(|(k, _)| k == key) {
            slot.1 = value;
        } else {
            self.attrs.push((key.to_string(), value));
        }
    }

    /// Removes an attribute, returning its value.
    pub fn remove(&mut self, key: &str) -> Option<String> {
        let i = self.attrs.iter().position(|(k, _)| k == key)?;
        Some(self.attrs.remove(i).1)
    }

    /// The first direct child with a tag.
    pub fn child(&self, tag: &str) -> Option<&Element> {
        self.children.iter().find(|c| c.tag == tag)
    }

    /// The first direct child with a tag, mutable.
    pub fn child_mut(&mut self, tag: &str) -> Option<&mut Element> {
        self.children.iter_mut().find(|c| c.tag == tag)
    }

    /// The first direct child with a tag, created (appended) if missing.
    pub fn child_or_insert(&mut self, tag: &str) -> &mut Element {
        if let Some(i) = self.children.iter().position(|c| c.tag == tag) {
            &mut self.children[i]
        } else {
            self.children.push(Element::new(tag));
            self.children.last_mut().expect("just pushed")
        }
    }

    /// Depth-first search for the first element with `tag` and `name`.
    pub fn find_named_mut(&mut self, tag: &str, name: &str) -> Option<&mut Element> {
        if self.tag == tag && self.get("name") == Some(name) {
            return Some(self);
        }
        for c in &mut self.children {
            if let Some(e) = c.find_named_mut(tag, name) {
                return Some(e);
            }
        }
        None
    }

    /// Depth-first search (read-only).
    pub fn find_named(&self, tag: &str, name: &str) -> Option<&Element> {
        if self.tag == tag && self.get("name") == Some(name) {
            return Some(self);
        }
        self.children.iter().find_map(|c| c.find_named(tag, name))
    }

    /// Visits every element depth-first, parents before children.
    pub fn walk_mut(&mut self, f: &mut impl FnMut(&mut Element)) {
        f(self);
        for c in &mut self.children {
            c.walk_mut(f);
        }
    }

    /// Visits every element depth-first (read-only).
    pub fn walk(&self, f: &mut impl FnMut(&Element)) {
        f(self);
        for c in &self.children {
            c.walk(f);
        }
    }

    /// Serialises the tree as XML text.
    pub fn to_xml(&self) -> String {
        let mut out = String::new();
        self.write(&mut out, 0);
        out
    }

    fn write(&self, out: &mut String, depth: usize) {
        for _ in 0..depth {
            out.push_str("  ");
        }
        let _ = write!(out, "<{}", self.tag);
        for (k, v) in &self.attrs {
            let _ = write!(out, " {}=\"{}\"", k, escape(v));
        }
        if self.children.is_empty() {
            out.push_str("/>\n");
        } else {
            out.push_str(">\n");
            for c in &self.children {
                c.write(out, depth + 1);
            }
            for _ in 0..depth {
                out.push_str("  ");
            }
            let _ = writeln!(out, "</{}>", self.tag);
        }
    }
}

fn escape(v: &str) -> String {
    v.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn convert(node: roxmltree::Node<'_, '_>) -> Element {
    let mut e = Element::new(node.tag_name().name());
    for a in node.attributes() {
        e.attrs.push((a.name().to_string(), a.value().to_string()));
    }
    for c in node.children().filter(|c| c.is_element()) {
        e.children.push(convert(c));
    }
    e
}

/// Parses a whitespace-separated float list.
pub fn floats(s: &str) -> Vec<f64> {
    s.split_whitespace()
        .filter_map(|t| t.parse::<f64>().ok())
        .collect()
}

/// Formats floats the way Python's `repr` would round-trip them (shortest exact form).
pub fn fmt_floats(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:?}"))
        .collect::<Vec<_>>()
        .join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_edit_write_round_trip() {
        let mut e = Element::parse(r#"<a x="1"><b name="n"/><c/></a>"#, "t").unwrap();
        e.find_named_mut("b", "n").unwrap().set("y", "2");
        let again = Element::parse(&e.to_xml(), "t").unwrap();
        assert_eq!(again.find_named("b", "n").unwrap().get("y"), Some("2"));
        assert_eq!(floats("1 2.5  -3"), vec![1.0, 2.5, -3.0]);
    }
}
