//! Integration tests of the `shepherd` binary on small experiment specs.
