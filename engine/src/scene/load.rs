use std::path::Path;

use super::check::position;
use super::model::Scene;
use crate::error::SceneError;

/// Reads and parses a scene file (not yet validated: overrides may follow).
pub fn load(path: &Path) -> Result<Scene, SceneError> {
    let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
        path: path.to_owned(),
        source,
    })?;
    parse(path, &text)
}

/// Parses scene text; `path` is only used to locate errors.
pub fn parse(path: &Path, text: &str) -> Result<Scene, SceneError> {
    ron::Options::default()
        .from_str::<Scene>(text)
        .map_err(|e| SceneError::Parse {
            path: path.to_owned(),
            line: e.span.start.line,
            col: e.span.start.col,
            message: e.code.to_string(),
        })
}

impl SceneError {
    /// Gives a check's error the line and column of its field in `text`, the scene's
    /// RON. `overridden` lists the fields the caller set after parsing (the command
    /// line's `--dp` sets `resolution`): their values are not the file's, and an error
    /// on one of them, or on a field within one, keeps no position.
    pub fn located_in(self, text: &str, overridden: &[&str]) -> SceneError {
        match self {
            SceneError::Invalid {
                path,
                at: None,
                field,
                value,
                expected,
            } => {
                let from_file = !overridden.iter().any(|o| {
                    field
                        .strip_prefix(o)
                        .is_some_and(|rest| rest.is_empty() || rest.starts_with(['.', '[']))
                });
                SceneError::Invalid {
                    at: from_file.then(|| position(text, &field)).flatten(),
                    path,
                    field,
                    value,
                    expected,
                }
            }
            other => other,
        }
    }

    /// `located_in` the file the error names, read again: an unreadable file leaves
    /// the error as it is.
    pub fn located(self, overridden: &[&str]) -> SceneError {
        match std::fs::read_to_string(self.path()) {
            Ok(text) => self.located_in(&text, overridden),
            Err(_) => self,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(field: &str, overridden: &[&str]) -> Option<(usize, usize)> {
        let text = "Scene(\n    resolution: Dp(0.0),\n    resolution_note: 1,\n)\n";
        let error = SceneError::Invalid {
            path: "scene.ron".into(),
            at: None,
            field: field.to_owned(),
            value: "0.0".to_owned(),
            expected: "expected a dp > 0".to_owned(),
        };
        match error.located_in(text, overridden) {
            SceneError::Invalid { at, .. } => at,
            other => panic!("not a broken rule: {other}"),
        }
    }

    #[test]
    fn a_field_the_caller_set_keeps_no_position() {
        assert_eq!(at("resolution.Dp", &[]), Some((2, 17)));
        assert_eq!(at("resolution.Dp", &["resolution"]), None);
        assert_eq!(at("resolution", &["resolution"]), None);
        assert_eq!(at("resolution_note", &["resolution"]), Some((3, 5)));
    }
}
