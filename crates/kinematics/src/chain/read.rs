//! Bounded reading of URDF text: regular files only, at most [`MAX_URDF_BYTES`], nesting at
//! most [`MAX_XML_DEPTH`] deep, and the parser's failures (even a panic) as [`ChainError`]s.

use std::io::Read;
use std::path::Path;

use crate::ChainError;

/// The largest URDF text read, in bytes (4 MiB).
pub const MAX_URDF_BYTES: u64 = 4 << 20;

/// The deepest nesting of XML elements accepted (a URDF needs about 5).
pub const MAX_XML_DEPTH: usize = 64;

/// The longest parser message kept, in characters.
const MAX_MESSAGE: usize = 400;

/// Reads a regular file of at most [`MAX_URDF_BYTES`] as UTF-8.
pub(super) fn read_text(path: &Path) -> Result<String, ChainError> {
    let io = |e: std::io::Error| ChainError::Io { message: e.to_string() };
    let meta = std::fs::metadata(path).map_err(io)?;
    if !meta.is_file() {
        return Err(ChainError::Io { message: "not a regular file".to_owned() });
    }
    if meta.len() > MAX_URDF_BYTES {
        return Err(ChainError::TooLarge { size: meta.len(), max: MAX_URDF_BYTES });
    }
    let mut bytes = Vec::new();
    std::fs::File::open(path).map_err(io)?.take(MAX_URDF_BYTES + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > MAX_URDF_BYTES {
        return Err(ChainError::TooLarge { size: bytes.len() as u64, max: MAX_URDF_BYTES });
    }
    String::from_utf8(bytes).map_err(|e| ChainError::Io { message: format!("not UTF-8: {e}") })
}

/// Parses the text with urdf-rs after checking its size and nesting depth.
pub(super) fn parse_robot(text: &str) -> Result<urdf_rs::Robot, ChainError> {
    if text.len() as u64 > MAX_URDF_BYTES {
        return Err(ChainError::TooLarge { size: text.len() as u64, max: MAX_URDF_BYTES });
    }
    let depth = xml_depth(text);
    if depth > MAX_XML_DEPTH {
        return Err(ChainError::Xml {
            message: format!("elements nested {depth} deep, more than {MAX_XML_DEPTH}"),
        });
    }
    match std::panic::catch_unwind(|| urdf_rs::read_from_string(text)) {
        Ok(Ok(robot)) => Ok(robot),
        Ok(Err(e)) => Err(ChainError::Xml { message: shorten(&e.to_string()) }),
        Err(_) => Err(ChainError::Xml { message: "the URDF parser failed on this text".to_owned() }),
    }
}

/// The message cut to [`MAX_MESSAGE`] characters.
fn shorten(message: &str) -> String {
    match message.char_indices().nth(MAX_MESSAGE) {
        Some((i, _)) => format!("{}...", &message[..i]),
        None => message.to_owned(),
    }
}

/// The deepest nesting of elements, by a scan of the tags that skips comments, CDATA,
/// processing instructions, declarations and quoted attribute values. Unclosed constructs end
/// the scan; the parser reports them.
fn xml_depth(text: &str) -> usize {
    let b = text.as_bytes();
    let skip_past = |from: usize, end: &str| text[from..].find(end).map(|k| from + k + end.len());
    let (mut i, mut depth, mut max) = (0, 0usize, 0);
    while let Some(k) = text[i..].find('<') {
        i += k;
        let rest = &text[i..];
        let next = if rest.starts_with("<!--") {
            skip_past(i + 4, "-->")
        } else if rest.starts_with("<![CDATA[") {
            skip_past(i + 9, "]]>")
        } else if rest.starts_with("<?") {
            skip_past(i + 2, "?>")
        } else if rest.starts_with("<!") {
            skip_past(i + 2, ">")
        } else {
            let closing = rest.starts_with("</");
            // The end of the tag, outside quotes.
            let mut quote = None;
            let mut end = None;
            for (j, &c) in b.iter().enumerate().skip(i + 1) {
                match (quote, c) {
                    (None, b'"' | b'\'') => quote = Some(c),
                    (Some(q), _) if c == q => quote = None,
                    (None, b'>') => {
                        end = Some(j);
                        break;
                    }
                    _ => {}
                }
            }
            end.map(|j| {
                if closing {
                    depth = depth.saturating_sub(1);
                } else if b[j - 1] != b'/' {
                    depth += 1;
                    max = max.max(depth);
                }
                j + 1
            })
        };
        match next {
            Some(n) => i = n,
            None => break,
        }
    }
    max
}
