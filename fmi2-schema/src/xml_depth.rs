//! A nesting-depth limit checked before an XML text is parsed. The XML parser builds its
//! tree recursively enough that a file nested tens of thousands of elements deep (20,000
//! `<a>` in a modelDescription.xml) overflowed the stack and aborted the process; the
//! files this master reads are a few levels deep (a modelDescription about 6, an SSD
//! about 10), so a limit far above that costs nothing and turns the abort into an error.

/// Deepest element nesting accepted in a modelDescription.xml, SSD or SSV.
pub const MAX_XML_DEPTH: usize = 256;

/// `Err` naming the depth and the line if `text` nests elements deeper than
/// [`MAX_XML_DEPTH`]. A linear scan of the markup: comments, processing instructions,
/// CDATA and declarations are skipped, quoted attribute values may hold `>`. Text that
/// is not well-formed is left for the parser to report.
pub fn check_depth(text: &str) -> Result<(), String> {
    let b = text.as_bytes();
    let mut depth = 0usize;
    let mut i = 0;
    let skip_to = |from: usize, end: &[u8]| -> usize {
        b[from..]
            .windows(end.len())
            .position(|w| w == end)
            .map_or(b.len(), |p| from + p + end.len())
    };
    while i < b.len() {
        if b[i] != b'<' {
            i += 1;
            continue;
        }
        let rest = &b[i + 1..];
        if rest.starts_with(b"!--") {
            i = skip_to(i + 4, b"-->");
        } else if rest.starts_with(b"![CDATA[") {
            i = skip_to(i + 9, b"]]>");
        } else if rest.starts_with(b"?") || rest.starts_with(b"!") {
            i = skip_to(i + 2, b">");
        } else if rest.starts_with(b"/") {
            depth = depth.saturating_sub(1);
            i = skip_to(i + 2, b">");
        } else {
            // A start tag: find its end outside quoted attribute values.
            let mut j = i + 1;
            let mut quote = None;
            while j < b.len() {
                match (quote, b[j]) {
                    (None, b'"' | b'\'') => quote = Some(b[j]),
                    (Some(q), c) if c == q => quote = None,
                    (None, b'>') => break,
                    _ => {}
                }
                j += 1;
            }
            let self_closing = j > 0 && j < b.len() && b[j - 1] == b'/';
            if !self_closing {
                depth += 1;
                if depth > MAX_XML_DEPTH {
                    let line = text[..i].matches('\n').count() + 1;
                    return Err(format!(
                        "elements nested more than {MAX_XML_DEPTH} deep (line {line}); refused before parsing"
                    ));
                }
            }
            i = j + 1;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_nesting_not_siblings_and_skips_markup_that_is_not_an_element() {
        let deep = |d: usize| format!("{}{}", "<a>".repeat(d), "</a>".repeat(d));
        assert!(check_depth(&deep(MAX_XML_DEPTH)).is_ok());
        let e = check_depth(&deep(MAX_XML_DEPTH + 1)).unwrap_err();
        assert!(e.contains("nested more than 256 deep (line 1)"), "{e}");
        assert!(check_depth(&deep(20_000)).is_err());
        // Siblings, self-closing tags, comments, CDATA, quoted '>' and '/': no depth.
        let flat = format!(
            "<?xml version=\"1.0\"?><r>{}</r>",
            "<v a=\"x>/\"/><!-- <a><a> --><![CDATA[<a><a>]]><w b='>'></w>".repeat(10_000)
        );
        assert!(check_depth(&flat).is_ok());
    }
}
