//! Indented XML elements with escaped attribute values, one element per line: what a
//! generator of `modelDescription.xml` needs, and nothing it would have to patch after.

use std::fmt::Write as _;

/// Writes indented XML elements: attributes in the order given, values escaped.
pub struct Xml {
    out: String,
    depth: usize,
}

impl Xml {
    /// A document that starts with the XML declaration (UTF-8).
    pub fn document() -> Self {
        Self {
            out: String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"),
            depth: 0,
        }
    }

    /// The text written so far (a complete document once every element is closed).
    pub fn finish(self) -> String {
        debug_assert_eq!(self.depth, 0, "an element is still open");
        self.out
    }

    /// Escapes an attribute value (the five XML special characters).
    pub fn escape(value: &str, out: &mut String) {
        for ch in value.chars() {
            match ch {
                '<' => out.push_str("&lt;"),
                '>' => out.push_str("&gt;"),
                '&' => out.push_str("&amp;"),
                '\'' => out.push_str("&apos;"),
                '"' => out.push_str("&quot;"),
                c => out.push(c),
            }
        }
    }

    fn tag(&mut self, name: &str, attributes: &[(&str, Option<String>)], close: &str) {
        self.out.push_str(&"  ".repeat(self.depth));
        self.out.push('<');
        self.out.push_str(name);
        for (key, value) in attributes {
            if let Some(value) = value {
                let _ = write!(self.out, " {key}=\"");
                Self::escape(value, &mut self.out);
                self.out.push('"');
            }
        }
        self.out.push_str(close);
        self.out.push('\n');
    }

    /// An element without children; attributes whose value is `None` are left out.
    pub fn empty(&mut self, name: &str, attributes: &[(&str, Option<String>)]) {
        self.tag(name, attributes, "/>");
    }

    /// Opens an element whose children follow, up to [`Self::close`].
    pub fn open(&mut self, name: &str, attributes: &[(&str, Option<String>)]) {
        self.tag(name, attributes, ">");
        self.depth += 1;
    }

    /// Closes the element [`Self::open`] opened last.
    pub fn close(&mut self, name: &str) {
        self.depth -= 1;
        let _ = writeln!(self.out, "{}</{name}>", "  ".repeat(self.depth));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elements_nest_by_line_and_values_are_escaped() {
        let mut x = Xml::document();
        x.open("a", &[("k", Some("<'&\">".into())), ("skipped", None)]);
        x.empty("b", &[]);
        x.close("a");
        assert_eq!(
            x.finish(),
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
             <a k=\"&lt;&apos;&amp;&quot;&gt;\">\n  <b/>\n</a>\n"
        );
    }
}
