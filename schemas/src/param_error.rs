//! The one error type of node parameters (`[nodes.NAME.params]` in a launch file): every node's
//! `check()` returns it, the launcher prints it with the file and the node's name before any
//! process starts.

/// A parameter that cannot be used: the key (dotted for nested tables, e.g.
/// `integrator.spectral_radius`), the value given where one is at fault, and what is wrong with
/// it with what is allowed. Shown as `KEY = VALUE WHY` (a value at fault) or `KEY: WHY`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{key}{}", match value { Some(v) => format!(" = {v} {why}"), None => format!(": {why}") })]
pub struct ParamError {
    /// The key, e.g. `waves.shortest_wavelength_m`.
    pub key: String,
    /// The value given, as written, when it is the value that is not allowed.
    pub value: Option<String>,
    /// What is wrong and what is allowed, e.g. `must be > 0`.
    pub why: String,
}

impl ParamError {
    /// An error of `key`.
    pub fn new(key: impl Into<String>, why: impl Into<String>) -> ParamError {
        ParamError {
            key: key.into(),
            value: None,
            why: why.into(),
        }
    }

    /// The value `value` of `key` is not allowed: `allowed` says what is (e.g. `must be > 0`).
    pub fn value(key: &str, value: impl std::fmt::Display, allowed: &str) -> ParamError {
        ParamError {
            key: key.into(),
            value: Some(value.to_string()),
            why: allowed.into(),
        }
    }

    /// The same error inside the table `table` (its key becomes `table.key`).
    pub fn within(self, table: &str) -> ParamError {
        ParamError {
            key: if self.key.is_empty() {
                table.to_string()
            } else {
                format!("{table}.{}", self.key)
            },
            value: self.value,
            why: self.why,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_the_nested_key_and_what_is_allowed() {
        let e = ParamError::value("shortest_wavelength_m", 0, "must be > 0").within("waves");
        assert_eq!(e.key, "waves.shortest_wavelength_m");
        assert_eq!(e.value.as_deref(), Some("0"));
        assert_eq!(e.to_string(), "waves.shortest_wavelength_m = 0 must be > 0");
        let e = ParamError::new("hull", "none given").within("scene");
        assert_eq!(e.to_string(), "scene.hull: none given");
    }
}
