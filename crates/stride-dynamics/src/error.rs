//! Typed errors of the model crate, and the helpers the loaders share: the messages of JSON
//! errors and the short form of numbers in messages.

use std::fmt;
use std::path::Path;

use thiserror::Error;

/// An error reading or validating robot parameters.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ModelError {
    /// The file could not be read.
    #[error("cannot read {origin}: {message}")]
    Io {
        /// The file that was read.
        origin: String,
        /// The operating system's message.
        message: String,
    },
    /// The JSON text is malformed, or a field is missing, unknown or of the wrong type.
    #[error("{origin}: {message}")]
    Parse {
        /// The file or source that was parsed.
        origin: String,
        /// The parser's message (names the field and the line).
        message: String,
    },
    /// A field has a value that is not physically meaningful.
    #[error("invalid value of `{field}`: {reason}")]
    Invalid {
        /// Dotted path of the offending field, e.g. `links.shin.mass`.
        field: String,
        /// Why the value is rejected.
        reason: String,
    },
}

impl ModelError {
    /// Shorthand for [`ModelError::Invalid`].
    pub fn invalid(field: &str, reason: String) -> ModelError {
        ModelError::Invalid {
            field: field.to_string(),
            reason,
        }
    }
}

impl ModelError {
    /// A [`ModelError::Parse`] for `error` found parsing `text` from `origin`, with the
    /// message of [`json_error_message`].
    pub fn parse(origin: &str, text: &str, error: &serde_json::Error) -> ModelError {
        ModelError::Parse {
            origin: origin.to_string(),
            message: json_error_message(text, error),
        }
    }
}

/// A number as messages print it: rounded to 15 significant digits (so `1 + x_s` prints
/// `0.455`, not `0.45499999999999996`), in positional form from `1e-4` to below `1e6`
/// (`0.2`, `-70`) and in exponent form outside (`1e-308`, `2.5e300`, not 300 digits).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = significant(self.0, 15);
        if v == 0.0 || !v.is_finite() || (1e-4..1e6).contains(&v.abs()) {
            write!(f, "{v}")
        } else {
            write!(f, "{v:e}")
        }
    }
}

/// `v` rounded to `digits` significant decimal digits (`digits` from 1 to 17; a
/// non-finite `v` is returned as it is).
pub fn significant(v: f64, digits: usize) -> f64 {
    if !v.is_finite() {
        return v;
    }
    let precision = digits.clamp(1, 17) - 1;
    format!("{v:.precision$e}").parse().unwrap_or(v)
}

/// Why a configuration file could not be turned into text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TextError {
    /// The operating system could not read the file (its message).
    Unreadable(String),
    /// The bytes are not UTF-8 text (what they are instead).
    Encoding(String),
}

/// The text of the model file at `path` ([`read_text`]) with its origin (the path as
/// text): an unreadable file is [`ModelError::Io`], bytes that are not UTF-8 text
/// [`ModelError::Parse`].
pub fn read_model_file(path: &Path) -> Result<(String, String), ModelError> {
    let origin = path.display().to_string();
    match read_text(path) {
        Ok(text) => Ok((origin, text)),
        Err(TextError::Unreadable(message)) => Err(ModelError::Io { origin, message }),
        Err(TextError::Encoding(message)) => Err(ModelError::Parse { origin, message }),
    }
}

/// The text of the file at `path`, which must be UTF-8. A UTF-16 or UTF-32 file (recognised
/// by its byte-order mark) and other bytes that are not UTF-8 are [`TextError::Encoding`]
/// with a message that says so; a UTF-8 byte-order mark is kept in the text, where
/// [`json_error_message`] names it.
pub fn read_text(path: &Path) -> Result<String, TextError> {
    let bytes = std::fs::read(path).map_err(|e| TextError::Unreadable(e.to_string()))?;
    let marks: [(&[u8], &str); 4] = [
        (&[0x00, 0x00, 0xFE, 0xFF], "UTF-32 (big-endian)"),
        (&[0xFF, 0xFE, 0x00, 0x00], "UTF-32 (little-endian)"),
        (&[0xFE, 0xFF], "UTF-16 (big-endian)"),
        (&[0xFF, 0xFE], "UTF-16 (little-endian)"),
    ];
    if let Some((mark, name)) = marks.iter().find(|(m, _)| bytes.starts_with(m)) {
        let hex: Vec<String> = mark.iter().map(|b| format!("{b:02X}")).collect();
        return Err(TextError::Encoding(format!(
            "the file is {name} text (it starts with the byte-order mark {}); save it as UTF-8 \
             without a byte-order mark",
            hex.join(" ")
        )));
    }
    String::from_utf8(bytes).map_err(|e| {
        TextError::Encoding(format!(
            "the file is not UTF-8 text (byte {} is not valid UTF-8); save it as UTF-8",
            e.utf8_error().valid_up_to()
        ))
    })
}

/// What JSON does not allow that a hand-edited file often holds: a UTF-8 byte-order mark
/// at the start, or a comment (`//`, `/*` or `#`) outside a string. The message names it
/// and its line and column.
fn not_json(text: &str) -> Option<String> {
    if text.starts_with('\u{feff}') {
        return Some(
            "the file starts with a byte-order mark (bytes EF BB BF), which JSON does not \
             allow; save it as UTF-8 without a byte-order mark"
                .to_string(),
        );
    }
    let bytes = text.as_bytes();
    let mut in_string = false;
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'\\' if in_string => i += 1,
            b'"' => in_string = !in_string,
            b'#' if !in_string => return Some(comment_message(text, i, "#")),
            b'/' if !in_string && matches!(bytes.get(i + 1), Some(b'/' | b'*')) => {
                return Some(comment_message(text, i, &text[i..i + 2]));
            }
            _ => {}
        }
        i += 1;
    }
    None
}

/// "a comment (`//`) at line L column C ...", for the comment starting at byte `at`.
fn comment_message(text: &str, at: usize, mark: &str) -> String {
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let column = before.len() - before.rfind('\n').map_or(0, |k| k + 1) + 1;
    let path = json_path_at(text, at);
    let place = if path.is_empty() {
        String::new()
    } else {
        format!(" (in `{path}`)")
    };
    format!(
        "a comment (`{mark}`) at line {line} column {column}{place}: JSON has no comments; \
         remove it"
    )
}

/// The message of a JSON error found parsing `text`, made to name what went wrong: the
/// dotted path of the field where the parser stopped (`at `links.shin.mass`: invalid type:
/// string "heavy", expected f64 at line 6 column 44`), a note when the offending token is a
/// NaN or an infinity (which JSON does not have), a plain message for an empty file, and
/// its own message for a byte-order mark or a comment (`//`, `/*`, `#`), which JSON does
/// not allow either.
/// Shared by the robot and gait loaders.
pub fn json_error_message(text: &str, error: &serde_json::Error) -> String {
    if text.trim().is_empty() {
        return "the file is empty: expected a JSON object".to_string();
    }
    if let Some(message) = not_json(text) {
        return message;
    }
    let Some(end) = byte_offset(text, error.line(), error.column()) else {
        return error.to_string();
    };
    let path = json_path_at(text, end);
    let mut message = if path.is_empty() {
        error.to_string()
    } else {
        format!("at `{path}`: {error}")
    };
    if is_non_finite_token(text, end) {
        message.push_str("; JSON has no NaN or Infinity: every value must be a finite number");
    }
    message
}

/// The byte offset just after the character at 1-based `line` and `column` (serde_json's
/// convention: the column of the last character read, counted in bytes; column 0 is the
/// start of the line). `None` when the error carries no position (line 0).
fn byte_offset(text: &str, line: usize, column: usize) -> Option<usize> {
    if line == 0 {
        return None;
    }
    let mut start = 0;
    for _ in 1..line {
        start += text.get(start..)?.find('\n')? + 1;
    }
    Some((start + column).min(text.len()))
}

/// Whether the token around the character before `end` reads NaN or Infinity (any case,
/// any sign).
fn is_non_finite_token(text: &str, end: usize) -> bool {
    let bytes = text.as_bytes();
    let is_token = |b: u8| b.is_ascii_alphanumeric() || matches!(b, b'+' | b'-' | b'.');
    let Some(last) = end.checked_sub(1) else {
        return false;
    };
    if !bytes.get(last).copied().is_some_and(is_token) {
        return false;
    }
    let mut from = last;
    while from > 0 && is_token(bytes[from - 1]) {
        from -= 1;
    }
    let mut to = last + 1;
    while to < bytes.len() && is_token(bytes[to]) {
        to += 1;
    }
    let token = text.get(from..to).unwrap_or("").to_ascii_lowercase();
    let unsigned = token.trim_start_matches(['+', '-']);
    unsigned.starts_with("nan") || unsigned.starts_with("inf")
}

/// One level of nesting of a JSON document, as scanned by [`json_path_at`].
enum Level {
    /// In an object: the key whose value is being read (after its `:`), and a string that
    /// may be the next key.
    Object {
        key: Option<String>,
        candidate: Option<String>,
    },
    /// In an array: the index of the element being read.
    Array { index: usize },
}

/// The dotted path (`links.shin.mass`, `links.foot.com[1]`) of the JSON value being read at
/// byte `end` of `text`: a scan of the brackets, keys and commas before it. Empty at the top
/// level. Malformed text gives the best path up to the point the scan understands; the scan
/// never fails.
pub fn json_path_at(text: &str, end: usize) -> String {
    let bytes = text.as_bytes();
    let end = end.min(bytes.len());
    let mut levels: Vec<Level> = Vec::new();
    let mut i = 0;
    while i < end {
        match bytes[i] {
            b'"' => {
                let mut j = i + 1;
                while j < end && bytes[j] != b'"' {
                    j += if bytes[j] == b'\\' { 2 } else { 1 };
                }
                if j >= end {
                    break;
                }
                if let Some(Level::Object {
                    key: None,
                    candidate,
                }) = levels.last_mut()
                {
                    *candidate = text.get(i + 1..j).map(str::to_string);
                }
                i = j;
            }
            b'{' => levels.push(Level::Object {
                key: None,
                candidate: None,
            }),
            b'[' => levels.push(Level::Array { index: 0 }),
            b'}' | b']' => {
                levels.pop();
            }
            b':' => {
                if let Some(Level::Object { key, candidate }) = levels.last_mut() {
                    *key = candidate.take();
                }
            }
            b',' => match levels.last_mut() {
                Some(Level::Object { key, candidate }) => {
                    *key = None;
                    *candidate = None;
                }
                Some(Level::Array { index }) => *index += 1,
                None => {}
            },
            _ => {}
        }
        i += 1;
    }
    let mut path = String::new();
    for level in &levels {
        match level {
            Level::Object { key: Some(k), .. } => {
                if !path.is_empty() {
                    path.push('.');
                }
                path.push_str(k);
            }
            Level::Object { key: None, .. } => {}
            Level::Array { index } => path.push_str(&format!("[{index}]")),
        }
    }
    path
}

/// Check that the JSON document `text` (a file holding `what`: "a robot", "a gait") gives
/// every struct as an object with named keys: serde also reads a struct from an array of its
/// fields in order, which a configuration file must not rely on (its keys are its
/// documentation). Arrays are accepted only at the dotted paths `allowed`. The error is the
/// message naming the first offending path; malformed JSON is left to the typed parse.
pub fn named_fields(text: &str, allowed: &[&str], what: &str) -> Result<(), String> {
    fn walk(value: &serde_json::Value, path: &str, allowed: &[&str]) -> Option<String> {
        match value {
            serde_json::Value::Array(_) if !allowed.contains(&path) => Some(path.to_string()),
            serde_json::Value::Object(map) => map.iter().find_map(|(k, v)| {
                let child = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                walk(v, &child, allowed)
            }),
            _ => None,
        }
    }
    let Ok(value) = serde_json::from_str::<serde_json::Value>(text) else {
        return Ok(());
    };
    match walk(&value, "", allowed) {
        None => Ok(()),
        Some(path) if path.is_empty() => Err(format!(
            "the file holds a JSON array; {what} file is a JSON object with named keys"
        )),
        Some(path) => Err(format!(
            "at `{path}`: a JSON array where an object with named keys is expected (fields \
             are read by name, not by position)"
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The path at the end of `prefix` (the scan stops there).
    fn path(prefix: &str) -> String {
        json_path_at(prefix, prefix.len())
    }

    #[test]
    fn the_path_follows_keys_objects_and_arrays() {
        assert_eq!(path(r#"{"a": {"b": 1, "c": "#), "a.c");
        assert_eq!(path(r#"{"a": {"b": 1, "c"#), "a");
        assert_eq!(path(r#"{"a": {"b": 1}, "#), "");
        assert_eq!(path(r#"{"a": {"b": 1}"#), "a");
        assert_eq!(path(r#"{"a": [1, [2, 3], 4"#), "a[2]");
        assert_eq!(path(r#"{"a": [1, [2, 3"#), "a[1][1]");
        // Braces, commas and escaped quotes inside strings are text.
        assert_eq!(path(r#"{"k\"{,": "v,}", "x": "#), "x");
        assert_eq!(path(r#"{"a": "unterminated, {"#), "a");
        assert_eq!(json_path_at(r#"{"a": 1}"#, 1000), "");
        assert_eq!(json_path_at("", 5), "");
    }

    #[test]
    fn non_finite_tokens_are_recognised() {
        for (text, at) in [
            ("[NaN]", 2),
            ("[-Infinity]", 3),
            ("[inf]", 2),
            ("[+nan]", 3),
        ] {
            assert!(is_non_finite_token(text, at), "{text}");
        }
        for (text, at) in [("[1.5]", 2), ("[null]", 2), ("", 0), ("[", 9)] {
            assert!(!is_non_finite_token(text, at), "{text}");
        }
    }

    #[test]
    fn numbers_print_short() {
        let cases = [
            (1e-308, "1e-308"),
            (1e308, "1e308"),
            (-2.5e300, "-2.5e300"),
            (0.45499999999999996, "0.455"),
            (5.7, "5.7"),
            (-70.0, "-70"),
            (0.0001, "0.0001"),
            (0.00001, "1e-5"),
            (123456.0, "123456"),
            (1e6, "1e6"),
            (1e9, "1e9"),
            (0.0, "0"),
            (f64::INFINITY, "inf"),
        ];
        for (v, text) in cases {
            assert_eq!(Num(v).to_string(), text, "{v:e}");
        }
        assert_eq!(significant(0.1 + 0.2, 15), 0.3);
        assert!(significant(f64::NAN, 15).is_nan());
    }

    #[test]
    fn positions_become_byte_offsets() {
        let text = "ab\ncd\nef";
        assert_eq!(byte_offset(text, 1, 2), Some(2));
        assert_eq!(byte_offset(text, 2, 0), Some(3));
        assert_eq!(byte_offset(text, 3, 2), Some(8));
        assert_eq!(byte_offset(text, 3, 99), Some(8));
        assert_eq!(byte_offset(text, 4, 1), None);
        assert_eq!(byte_offset(text, 0, 0), None);
    }
}
