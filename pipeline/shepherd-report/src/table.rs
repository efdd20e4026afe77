//! A report table: typed cells rendered three ways — full precision in CSV, rounded for
//! Markdown and HTML.

/// One cell of a table.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Text(String),
    /// A measured number; NaN means undefined and shows as "–".
    Num(f64),
    Count(usize),
    /// A p-value.
    P(f64),
}

impl Value {
    pub fn text(s: impl Into<String>) -> Self {
        Value::Text(s.into())
    }

    /// Rounded for a reader: 3 significant decimals below 1, 2 below 100, 1 above.
    pub fn display(&self) -> String {
        match self {
            Value::Text(s) => s.clone(),
            Value::Count(n) => n.to_string(),
            Value::Num(x) if !x.is_finite() => {
                if x.is_nan() {
                    "–".to_string()
                } else if *x > 0.0 {
                    "∞".to_string()
                } else {
                    "−∞".to_string()
                }
            }
            Value::Num(x) => {
                let a = x.abs();
                let s = if a >= 100.0 {
                    format!("{x:.1}")
                } else if a >= 1.0 {
                    format!("{x:.2}")
                } else {
                    format!("{x:.3}")
                };
                s.replacen('-', "−", 1)
            }
            Value::P(p) if p.is_nan() => "–".to_string(),
            Value::P(p) if *p < 0.001 => "<0.001".to_string(),
            Value::P(p) => format!("{p:.3}"),
        }
    }

    /// Full precision for a machine; undefined numbers are empty.
    pub fn csv(&self) -> String {
        match self {
            Value::Text(s) => s.clone(),
            Value::Count(n) => n.to_string(),
            Value::Num(x) | Value::P(x) if x.is_nan() => String::new(),
            Value::Num(x) | Value::P(x) => x.to_string(),
        }
    }

    /// Whether the cell right-aligns (numbers do).
    pub fn numeric(&self) -> bool {
        !matches!(self, Value::Text(_))
    }
}

/// A table with a file stem (for `tables/<stem>.csv`), a title and an optional note.
#[derive(Debug, Clone)]
pub struct Table {
    pub stem: String,
    pub title: String,
    pub header: Vec<String>,
    pub rows: Vec<Vec<Value>>,
    pub note: Option<String>,
}

impl Table {
    pub fn new(stem: &str, title: &str, header: &[&str]) -> Self {
        Self {
            stem: stem.to_string(),
            title: title.to_string(),
            header: header.iter().map(|h| h.to_string()).collect(),
            rows: Vec::new(),
            note: None,
        }
    }

    pub fn with_note(mut self, note: &str) -> Self {
        self.note = Some(note.to_string());
        self
    }

    pub fn push(&mut self, row: Vec<Value>) {
        debug_assert_eq!(row.len(), self.header.len(), "row width of {}", self.stem);
        self.rows.push(row);
    }

    /// RFC 4180 CSV (fields with a comma, quote or newline are quoted).
    pub fn to_csv(&self) -> String {
        let mut out = String::new();
        let line = |fields: Vec<String>| -> String {
            let quoted: Vec<String> = fields.into_iter().map(|f| csv_field(&f)).collect();
            quoted.join(",") + "\n"
        };
        out += &line(self.header.clone());
        for row in &self.rows {
            out += &line(row.iter().map(Value::csv).collect());
        }
        out
    }
}

fn csv_field(field: &str) -> String {
    if field.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", field.replace('"', "\"\""))
    } else {
        field.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_quotes_what_needs_quoting_and_keeps_precision() {
        let mut t = Table::new("t", "T", &["name", "x"]);
        t.push(vec![Value::text("a, \"b\""), Value::Num(0.1 + 0.2)]);
        t.push(vec![Value::text("nan"), Value::Num(f64::NAN)]);
        assert_eq!(
            t.to_csv(),
            "name,x\n\"a, \"\"b\"\"\",0.30000000000000004\nnan,\n"
        );
    }

    #[test]
    fn display_rounds_by_magnitude() {
        assert_eq!(Value::Num(1710.44).display(), "1710.4");
        assert_eq!(Value::Num(-4.816).display(), "−4.82");
        assert_eq!(Value::Num(0.12345).display(), "0.123");
        assert_eq!(Value::Num(f64::NAN).display(), "–");
        assert_eq!(Value::P(0.0004).display(), "<0.001");
    }
}
