//! A minimal XML writer for the SSP files: elements, escaped attributes, indentation.
//! The files are small and written once, so clarity matters more than speed.

use std::fmt::Write;

/// An XML document being written, element by element.
pub(crate) struct XmlOut {
    text: String,
    open: Vec<&'static str>,
}

impl XmlOut {
    /// A document with the XML declaration.
    pub(crate) fn new() -> Self {
        Self {
            text: "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n".to_owned(),
            open: Vec::new(),
        }
    }

    fn start_tag(&mut self, name: &str, attrs: &[(&str, &str)]) {
        for _ in 0..self.open.len() {
            self.text.push_str("  ");
        }
        self.text.push('<');
        self.text.push_str(name);
        for (k, v) in attrs {
            let _ = write!(self.text, " {k}=\"{}\"", escape(v));
        }
    }

    /// Opens `<name attrs...>`; close it with [`Self::close`].
    pub(crate) fn open(&mut self, name: &'static str, attrs: &[(&str, &str)]) {
        self.start_tag(name, attrs);
        self.text.push_str(">\n");
        self.open.push(name);
    }

    /// Writes `<name attrs.../>`.
    pub(crate) fn empty(&mut self, name: &str, attrs: &[(&str, &str)]) {
        self.start_tag(name, attrs);
        self.text.push_str("/>\n");
    }

    /// Writes `<name attrs.../>` with owned attribute values.
    pub(crate) fn empty_owned(&mut self, name: &str, attrs: &[(&str, String)]) {
        let borrowed: Vec<(&str, &str)> = attrs.iter().map(|(k, v)| (*k, v.as_str())).collect();
        self.empty(name, &borrowed);
    }

    /// Closes the innermost open element.
    pub(crate) fn close(&mut self) {
        let name = self.open.pop().expect("close matches an open");
        for _ in 0..self.open.len() {
            self.text.push_str("  ");
        }
        let _ = writeln!(self.text, "</{name}>");
    }

    /// The finished document.
    pub(crate) fn finish(self) -> String {
        assert!(self.open.is_empty(), "unclosed elements: {:?}", self.open);
        self.text
    }
}

/// Escapes text for an attribute value in double quotes.
fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\n' => out.push_str("&#10;"),
            '\r' => out.push_str("&#13;"),
            '\t' => out.push_str("&#9;"),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_and_nests() {
        let mut x = XmlOut::new();
        x.open("a", &[("n", "x<\"&>\ny")]);
        x.empty("b", &[]);
        x.close();
        assert_eq!(
            x.finish(),
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<a n=\"x&lt;&quot;&amp;&gt;&#10;y\">\n  <b/>\n</a>\n"
        );
    }
}
