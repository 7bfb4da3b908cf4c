//! Names people give things (gliders, missions, datasets, token labels, waypoints): one rule
//! for every caller, the service's handlers and the store alike.
//!
//! A name is shown in tables, logs and terminals, and a glider's may stand for its id in a URL.
//! So it is trimmed, 1 to `max_chars` characters, and holds no control character (C0, DEL, C1:
//! a terminal would act on `ESC[...`, a log line would split at a newline) and no invisible
//! formatting character (zero-width spaces, bidirectional overrides) that makes two different
//! names look alike. A glider's name also may not have the shape of a glider id (a UUID), so
//! it can never be another glider's id.

/// A name that breaks the rule, saying how.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{message}")]
pub struct NameError {
    pub message: String,
}

/// Characters that are not control characters but are invisible or reorder text.
fn is_invisible_format(c: char) -> bool {
    matches!(c, '\u{200B}'..='\u{200F}' | '\u{202A}'..='\u{202E}' | '\u{2060}'..='\u{2064}' | '\u{2066}'..='\u{2069}' | '\u{FEFF}')
}

/// The name, trimmed, if it follows the rule (the caller's error names the field).
pub fn checked_name(name: &str, max_chars: usize) -> Result<String, NameError> {
    let fail = |message: String| Err(NameError { message });
    // Before trimming: a trailing newline is an attempt, not padding.
    if let Some(c) = name
        .chars()
        .find(|&c| c.is_control() || is_invisible_format(c))
    {
        return fail(format!(
            "a name may not hold the control or invisible character U+{:04X}",
            c as u32
        ));
    }
    let trimmed = name.trim();
    let chars = trimmed.chars().count();
    if chars == 0 || chars > max_chars {
        return fail(format!(
            "a name of 1 to {max_chars} characters is needed, got {chars}"
        ));
    }
    Ok(trimmed.to_string())
}

/// Longest glider name, characters.
pub const MAX_GLIDER_NAME_CHARS: usize = 100;

/// A glider's name: [`checked_name`], and not shaped like a glider id.
pub fn checked_glider_name(name: &str) -> Result<String, NameError> {
    let name = checked_name(name, MAX_GLIDER_NAME_CHARS)?;
    if uuid::Uuid::parse_str(&name).is_ok() {
        return Err(NameError {
            message: format!(
                "`{name}` has the shape of a glider id, so it could be another glider's: \
                 give a name such as SEA041"
            ),
        });
    }
    Ok(name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_trimmed_and_bounded() {
        assert_eq!(
            checked_name("  Nice to Calvi ", 20).unwrap(),
            "Nice to Calvi"
        );
        assert!(checked_name("   ", 20).is_err());
        assert!(checked_name(&"x".repeat(21), 20).is_err());
        // Characters, not bytes: ten accented letters fit ten.
        assert!(checked_name(&"é".repeat(10), 10).is_ok());
    }

    #[test]
    fn control_and_invisible_characters_are_refused() {
        for bad in [
            "SEA\u{7}",
            "SEA\n041",
            "\u{1b}[31mSEA",
            "SEA\u{0}",
            "SEA\u{7f}",
            "SEA\u{85}1",
            "SEA\r\n",
            "SEA\u{202E}140",
            "SEA\u{200B}041",
        ] {
            let e = checked_name(bad, 100).unwrap_err();
            assert!(e.message.contains("U+"), "{bad:?}: {e}");
        }
        // Letters of any script are names.
        assert!(checked_name("Glider Ærø 海", 100).is_ok());
    }

    #[test]
    fn a_glider_name_cannot_be_an_id() {
        let id = uuid::Uuid::new_v4().to_string();
        assert!(checked_glider_name(&id).is_err());
        assert!(checked_glider_name(&id.to_uppercase()).is_err());
        assert_eq!(checked_glider_name(" SEA041 ").unwrap(), "SEA041");
    }
}
