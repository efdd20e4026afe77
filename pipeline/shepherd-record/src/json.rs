//! JSON text of the MCAP messages, written by hand into one reused buffer.
//!
//! A recorded main-env step is about 110 numbers (50 sheep × 2 coordinates, the dog, its
//! action, the option and the metrics); going through `serde` costs a generic serializer call
//! per number and a buffer per message, which showed as most of the MCAP writer's time. The
//! numbers are formatted as `serde_json` formats them (`zmij`, the shortest text that reads
//! back to the same `f64`; non-finite numbers as `null`), so the messages parse to the same
//! values; the tests check it against `serde_json`. Positions can be written as `f32`
//! (`number_array`, `point` of `f32`): the shortest text that reads back to the same `f32`, about half
//! the digits of an `f64`, so half the bytes to format, compress and hash.

/// A number as `serde_json` writes it: the shortest text that reads back to the same value
/// of its type (`zmij`), `null` if it is not finite.
pub trait JsonNumber: Copy {
    fn write(self, out: &mut Vec<u8>);
}

macro_rules! json_number {
    ($t:ty) => {
        impl JsonNumber for $t {
            fn write(self, out: &mut Vec<u8>) {
                if self.is_finite() {
                    let mut text = zmij::Buffer::new();
                    out.extend_from_slice(text.format_finite(self).as_bytes());
                } else {
                    out.extend_from_slice(b"null");
                }
            }
        }
    };
}
json_number!(f64);
json_number!(f32);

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

    fn integer(&mut self, value: impl itoa::Integer) {
        let mut text = itoa::Buffer::new();
        self.bytes.extend_from_slice(text.format(value).as_bytes());
    }

    pub fn f64(&mut self, name: &str, value: f64) -> &mut Self {
        self.key(name);
        value.write(&mut self.bytes);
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
    pub fn point<N: JsonNumber>(&mut self, name: &str, x: N, y: N) -> &mut Self {
        self.key(name);
        self.bytes.extend_from_slice(b"{\"x\":");
        x.write(&mut self.bytes);
        self.bytes.extend_from_slice(b",\"y\":");
        y.write(&mut self.bytes);
        self.bytes.push(b'}');
        self
    }

    pub fn number_array<N: JsonNumber>(
        &mut self,
        name: &str,
        values: impl Iterator<Item = N>,
    ) -> &mut Self {
        self.key(name).array(values, |o, v| v.write(&mut o.bytes));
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
            .number_array("x", NUMBERS.iter().copied())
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
            .number_array("inf", [f64::INFINITY, 1.0].into_iter())
            .end()
            .to_vec();
        assert_eq!(parse(&text), json!({"nan": null, "inf": [null, 1.0]}));
    }

    #[test]
    fn f32_numbers_read_back_to_the_same_f32() {
        let values: Vec<f32> = NUMBERS
            .iter()
            .map(|&v| v as f32)
            .filter(|v| v.is_finite())
            .chain([37.212_345, 1e-40, -0.0, 99.999_99])
            .collect();
        let mut o = JsonObject::default();
        let text = o
            .begin()
            .number_array("x", values.iter().copied())
            .point("p", values[0], f32::NAN)
            .end()
            .to_vec();
        let v = parse(&text);
        for (read, &written) in v["x"].as_array().unwrap().iter().zip(&values) {
            assert_eq!((read.as_f64().unwrap() as f32).to_bits(), written.to_bits());
        }
        assert_eq!(v["p"]["y"], Value::Null);
        // The text is the shortest: 0.1 as f32 is written "0.1", not "0.10000000149011612".
        let short = o
            .begin()
            .number_array("x", [0.1f32].into_iter())
            .end()
            .to_vec();
        assert_eq!(short, b"{\"x\":[0.1]}");
    }

    #[test]
    fn empty_objects_and_arrays() {
        let mut o = JsonObject::default();
        assert_eq!(o.begin().end(), b"{}");
        let text = o
            .begin()
            .number_array("x", std::iter::empty::<f64>())
            .uint_array("c", &[])
            .end()
            .to_vec();
        assert_eq!(parse(&text), json!({"x": [], "c": []}));
    }
}
