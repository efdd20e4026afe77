//! JSON text of the MCAP messages, written by hand into one reused buffer.
//!
//! A recorded main-env step is about 110 numbers (50 sheep × 2 coordinates, the dog, its
//! action, the option and the metrics); going through `serde` costs a generic serializer call
//! per number and a buffer per message, which showed as most of the MCAP writer's time. The
//! numbers are formatted as `serde_json` formats them (`zmij`, the shortest text that reads
//! back to the same `f64`; non-finite numbers as `null`), so the messages parse to the same
//! values; the tests check it against `serde_json`.

/// One JSON object being written: `begin`, then `key` + a value per field, then `end`.
#[derive(Debug, Default)]
pub struct JsonObject {
    bytes: Vec<u8>,
}

impl JsonObject {
    /// Starts a new object, dropping the previous one (the buffer is kept).
    pub fn begin(&mut self) -> &mut Self {
        self.bytes.clear();
        self.bytes.push(b'{');
        self
    }

    /// Ends the object and returns its text.
    pub fn end(&mut self) -> &[u8] {
        self.bytes.push(b'}');
        &self.bytes
    }

    /// Writes `"name":`, after a comma unless it is the first field. Names are ASCII
    /// identifiers chosen by this crate, so they need no escaping.
    fn key(&mut self, name: &str) -> &mut Self {
        debug_assert!(name.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_'));
        if self.bytes.last() != Some(&b'{') {
            self.bytes.push(b',');
        }
        self.bytes.push(b'"');
        self.bytes.extend_from_slice(name.as_bytes());
        self.bytes.extend_from_slice(b"\":");
        self
    }

    fn number(&mut self, value: f64) {
        if value.is_finite() {
            let mut text = zmij::Buffer::new();
            self.bytes
                .extend_from_slice(text.format_finite(value).as_bytes());
        } else {
            self.bytes.extend_from_slice(b"null");
        }
    }

    fn integer(&mut self, value: impl itoa::Integer) {
        let mut text = itoa::Buffer::new();
        self.bytes.extend_from_slice(text.format(value).as_bytes());
    }

    pub fn f64(&mut self, name: &str, value: f64) -> &mut Self {
        self.key(name).number(value);
        self
    }

    pub fn uint(&mut self, name: &str, value: impl itoa::Integer) -> &mut Self {
        self.key(name).integer(value);
        self
    }

    /// A string, escaped as `serde_json` escapes it.
    pub fn str(&mut self, name: &str, value: &str) -> &mut Self {
        self.key(name);
        serde_json::to_writer(&mut self.bytes, value).expect("writing to a Vec cannot fail");
        self
    }

    /// A point as the schemas spell it: `{"x":…,"y":…}`.
    pub fn point(&mut self, name: &str, x: f64, y: f64) -> &mut Self {
        self.key(name);
        self.bytes.extend_from_slice(b"{\"x\":");
        self.number(x);
        self.bytes.extend_from_slice(b",\"y\":");
        self.number(y);
        self.bytes.push(b'}');
        self
    }

    pub fn f64_array(&mut self, name: &str, values: impl Iterator<Item = f64>) -> &mut Self {
        self.key(name).array(values, Self::number);
        self
    }

    pub fn uint_array(&mut self, name: &str, values: &[u32]) -> &mut Self {
        self.key(name)
            .array(values.iter().copied(), |o, v: u32| o.integer(v));
        self
    }

    fn array<T>(&mut self, values: impl Iterator<Item = T>, mut item: impl FnMut(&mut Self, T)) {
        self.bytes.push(b'[');
        for (i, value) in values.enumerate() {
            if i > 0 {
                self.bytes.push(b',');
            }
            item(self, value);
        }
        self.bytes.push(b']');
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::{json, Value};

    /// Awkward numbers: tiny, huge, negative zero, subnormal, integral, many digits.
    const NUMBERS: [f64; 9] = [
        0.1 + 0.2,
        -0.0,
        1e-7,
        123.456_789_012_345_68,
        1e300,
        5e-324,
        2.0,
        -17.25,
        f64::MAX,
    ];

    fn parse(bytes: &[u8]) -> Value {
        serde_json::from_slice(bytes).expect("valid JSON")
    }

    #[test]
    fn parses_to_the_values_serde_json_writes() {
        let mut o = JsonObject::default();
        let text = o
            .begin()
            .uint("scenario", 3u32)
            .uint("n_sheep", 50usize)
            .str("env", "main \"quoted\" \\ é")
            .point("position", NUMBERS[0], NUMBERS[3])
            .f64_array("x", NUMBERS.iter().copied())
            .uint_array("cluster", &[0, 1, 1, u32::MAX])
            .f64("reward", -0.005)
            .end()
            .to_vec();
        let expected = json!({
            "scenario": 3,
            "n_sheep": 50,
            "env": "main \"quoted\" \\ é",
            "position": {"x": NUMBERS[0], "y": NUMBERS[3]},
            "x": NUMBERS,
            "cluster": [0, 1, 1, u32::MAX],
            "reward": -0.005,
        });
        assert_eq!(parse(&text), expected);
        // Every number reads back to the same bits (the positions must be the simulation's).
        let x = parse(&text)["x"].as_array().unwrap().clone();
        for (read, &written) in x.iter().zip(&NUMBERS) {
            assert_eq!(read.as_f64().unwrap().to_bits(), written.to_bits());
        }
    }

    #[test]
    fn numbers_are_the_text_serde_json_writes_and_non_finite_ones_are_null() {
        let mut o = JsonObject::default();
        for value in NUMBERS {
            let ours = o.begin().f64("v", value).end().to_vec();
            assert_eq!(ours, serde_json::to_vec(&json!({ "v": value })).unwrap());
        }
        let text = o
            .begin()
            .f64("nan", f64::NAN)
            .f64_array("inf", [f64::INFINITY, 1.0].into_iter())
            .end()
            .to_vec();
        assert_eq!(parse(&text), json!({"nan": null, "inf": [null, 1.0]}));
    }

    #[test]
    fn empty_objects_and_arrays() {
        let mut o = JsonObject::default();
        assert_eq!(o.begin().end(), b"{}");
        let text = o
            .begin()
            .f64_array("x", std::iter::empty())
            .uint_array("c", &[])
            .end()
            .to_vec();
        assert_eq!(parse(&text), json!({"x": [], "c": []}));
    }
}
