//! Configurations that passed their rules, as a type of their own: a [`Valid<T>`] is made only
//! by [`Valid::new`], which runs `T`'s [`Rules`], so code that takes a `Valid<TrainConfig>` (an
//! agent's constructor) or a `Valid<AnalysisConfig>` (the analysis) cannot be handed settings
//! nobody checked. The game's own rules give a [`crate::Game`] the same way
//! ([`crate::GameConfig::validate`]).

use serde::Serialize;
use std::ops::Deref;

/// The rules of a configuration, checked once at the edge.
pub trait Rules {
    /// A broken rule: names the field and the rule.
    type Error: std::error::Error;

    /// Checks every rule.
    fn check(&self) -> Result<(), Self::Error>;
}

/// A `T` whose rules were checked. It reads as a `T` ([`Deref`]) and cannot be changed: to
/// change a setting, take [`Valid::into_inner`], change it and check it again.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(transparent)]
pub struct Valid<T>(T);

impl<T: Rules> Valid<T> {
    /// `config`, once its rules pass.
    pub fn new(config: T) -> Result<Self, T::Error> {
        config.check()?;
        Ok(Self(config))
    }
}

impl<T> Valid<T> {
    /// The settings, to change and check again.
    pub fn into_inner(self) -> T {
        self.0
    }
}

impl<T> Deref for Valid<T> {
    type Target = T;

    fn deref(&self) -> &T {
        &self.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, thiserror::Error)]
    #[error("x must be positive (got {0})")]
    struct Negative(i32);

    #[derive(Debug)]
    struct X(i32);

    impl Rules for X {
        type Error = Negative;
        fn check(&self) -> Result<(), Negative> {
            if self.0 > 0 { Ok(()) } else { Err(Negative(self.0)) }
        }
    }

    #[test]
    fn only_settings_that_pass_their_rules_become_valid() {
        assert_eq!(Valid::new(X(3)).unwrap().0.0, 3);
        assert_eq!(Valid::new(X(-1)).err().unwrap().to_string(), "x must be positive (got -1)");
    }
}
