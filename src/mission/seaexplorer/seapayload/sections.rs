//! A payload file's text split into its sections: `key=value` lines under `[section]`
//! headers (the global settings before the first), each key once per section, comments and
//! blank lines skipped. What the sections mean is read by the caller.

use super::SeaPayloadError;

/// One `key=value` line.
pub(super) struct Entry {
    pub(super) key: String,
    pub(super) value: String,
    pub(super) line: usize,
}

/// A `[section]` with its lines; the global settings are the section before the first header.
pub(super) struct Section {
    pub(super) name: String,
    pub(super) line: usize,
    pub(super) entries: Vec<Entry>,
}

impl Section {
    pub(super) fn get(&self, key: &str) -> Option<&Entry> {
        self.entries
            .iter()
            .find(|e| e.key.eq_ignore_ascii_case(key))
    }
}

/// A slot section `[Jn]`.
pub(super) fn is_slot(name: &str) -> bool {
    let mut chars = name.chars();
    matches!(chars.next(), Some('J' | 'j'))
        && !chars.as_str().is_empty()
        && chars.all(|c| c.is_ascii_digit())
}

/// Splits `text` into its sections, the global one first; a comment after a value is noted in
/// `notes`. Errors name the line.
pub(super) fn read_sections(
    text: &str,
    origin: &str,
    notes: &mut Vec<String>,
) -> Result<Vec<Section>, SeaPayloadError> {
    let error = |line: usize, message: String| SeaPayloadError {
        origin: origin.into(),
        line,
        message,
    };
    let mut sections = vec![Section {
        name: String::new(),
        line: 0,
        entries: Vec::new(),
    }];
    let mut trailing_comments = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        let raw = if k == 0 {
            raw.strip_prefix('\u{feff}').unwrap_or(raw)
        } else {
            raw
        };
        let trimmed = raw.trim();
        if trimmed.is_empty() || trimmed.starts_with('#') {
            continue;
        }
        // No name or value of the format holds a '#': what follows one is a comment.
        let content = match trimmed.split_once('#') {
            Some((before, _)) => {
                trailing_comments.push(line.to_string());
                before.trim()
            }
            None => trimmed,
        };
        if let Some(inner) = content.strip_prefix('[') {
            let name = inner
                .strip_suffix(']')
                .map(str::trim)
                .filter(|n| !n.is_empty() && !n.contains(['[', ']']))
                .ok_or_else(|| {
                    error(
                        line,
                        format!("'{content}' is not a section header: write [J4] or [DEVICE]"),
                    )
                })?;
            if let Some(first) = sections
                .iter()
                .skip(1)
                .find(|s| s.name.eq_ignore_ascii_case(name))
            {
                return Err(error(
                    line,
                    format!(
                        "section [{name}] is given twice (first on line {})",
                        first.line
                    ),
                ));
            }
            sections.push(Section {
                name: name.to_string(),
                line,
                entries: Vec::new(),
            });
            continue;
        }
        let (key, value) = content.split_once('=').ok_or_else(|| {
            error(
                line,
                format!("'{content}' is not of the form key=value (or a [section])"),
            )
        })?;
        let (key, value) = (key.trim(), value.trim());
        if key.is_empty() {
            return Err(error(line, format!("'{content}' has no key before '='")));
        }
        // `sections` starts with the global section and only grows.
        let Some(section) = sections.last_mut() else {
            continue;
        };
        if let Some(first) = section.get(key) {
            return Err(error(
                line,
                format!("{key} is given twice (first on line {})", first.line),
            ));
        }
        section.entries.push(Entry {
            key: key.into(),
            value: value.into(),
            line,
        });
    }
    if !trailing_comments.is_empty() {
        notes.push(format!(
            "line {}: a comment after a value, which the glider's own reader does not allow \
             (\"do not add blanks or comments at end of line\"): glidepath ignored it",
            trailing_comments.join(", ")
        ));
    }
    Ok(sections)
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::{assert_line_errors, swap};

    #[test]
    fn malformed_lines_name_the_line_and_the_problem() {
        assert_line_errors(&[
            (swap("[J3]", "[J3"), 9, "not a section header"),
            (
                swap("[J3]", "[J2]"),
                9,
                "[J2] is given twice (first on line 5)",
            ),
            (
                swap("device=AROD_FT", "device=AROD_FT\nDEVICE=X"),
                12,
                "twice (first on line 11)",
            ),
            (swap("id=sea999", "just words"), 2, "key=value"),
            (swap("id=sea999", "=sea999"), 2, "no key"),
        ]);
    }
}
