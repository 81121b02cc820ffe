//! A strict reader over the parsed TOML document that keeps every value's
//! place in the file, so that each refusal names the file, line, column and
//! field (`process.gap`, `cooling[1].outer[3]`) and, for an unknown key, the
//! keys that would be accepted. serde's derive cannot do this: it truncates
//! `[x, y, z]` into `[f64; 2]` silently and loses positions after parsing.

use std::ops::Range;

use toml::Spanned;
use toml::de::{DeArray, DeTable, DeValue};

use super::ProductError;
use crate::geom::Point;

/// The product text with its name, for turning byte spans into line:column.
pub(super) struct Source<'a> {
    pub file: &'a str,
    pub text: &'a str,
}

impl Source<'_> {
    /// An error at a byte span of the text (1-based line and column in
    /// characters, as editors count them).
    pub fn error(&self, span: &Range<usize>, message: impl Into<String>) -> ProductError {
        let start = span.start.min(self.text.len());
        let before = &self.text[..start];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let column = before[line_start..].chars().count() + 1;
        ProductError::At {
            file: self.file.to_string(),
            line,
            column,
            message: message.into(),
        }
    }
}

/// A number as a message shows it: plain when moderate, else `1e300`.
pub(super) fn fmt_num(v: f64) -> String {
    if v != 0.0 && !(1e-4..1e7).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// One TOML table and its dotted name in the file (`process`, `cooling[1]`).
pub(super) struct Table<'a, 'i> {
    pub src: &'a Source<'a>,
    pub table: &'a DeTable<'i>,
    pub span: Range<usize>,
    pub name: String,
}

/// A value with its span and its full field name, for messages.
pub(super) struct Field<'a, 'i> {
    pub value: &'a DeValue<'i>,
    pub span: Range<usize>,
    pub name: String,
}

fn value_kind(value: &DeValue<'_>) -> &'static str {
    match value {
        DeValue::String(_) => "a string",
        DeValue::Integer(_) => "an integer",
        DeValue::Float(_) => "a float",
        DeValue::Boolean(_) => "a boolean",
        DeValue::Datetime(_) => "a date-time",
        DeValue::Array(_) => "an array",
        DeValue::Table(_) => "a table",
    }
}

impl<'a, 'i> Table<'a, 'i> {
    /// Refuses any key not in `accepted`, naming the first one in file order.
    pub fn check_keys(&self, accepted: &[&str]) -> Result<(), ProductError> {
        let unknown = self
            .table
            .iter()
            .filter(|(key, _)| !accepted.contains(&key.get_ref().as_ref()))
            .min_by_key(|(key, _)| key.span().start);
        match unknown {
            None => Ok(()),
            Some((key, _)) => {
                let place = if self.name.is_empty() {
                    "at the top level".to_string()
                } else {
                    format!("in {}", self.name)
                };
                Err(self.src.error(
                    &key.span(),
                    format!(
                        "unknown key `{}` {place}; accepted keys: {}",
                        key.get_ref(),
                        accepted.join(", ")
                    ),
                ))
            }
        }
    }

    fn child_name(&self, key: &str) -> String {
        if self.name.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.name)
        }
    }

    pub fn get(&self, key: &str) -> Option<Field<'a, 'i>> {
        self.table.get(key).map(|v| Field {
            value: v.get_ref(),
            span: v.span(),
            name: self.child_name(key),
        })
    }

    pub fn require(&self, key: &str) -> Result<Field<'a, 'i>, ProductError> {
        self.get(key).ok_or_else(|| {
            let place = if self.name.is_empty() {
                "the product file".to_string()
            } else {
                format!("[{}]", self.name)
            };
            self.src.error(&self.span, format!("{place} needs `{key}`"))
        })
    }

    /// A sub-table (`[domain]`), if present.
    pub fn table(&self, key: &str) -> Result<Option<Table<'a, 'i>>, ProductError> {
        self.get(key).map(|f| f.table(self.src)).transpose()
    }

    /// A number that must be given and be `> 0` (spec §1).
    pub fn positive(&self, key: &str, unit: &str) -> Result<f64, ProductError> {
        let field = self.require(key)?;
        field.positive(self.src, unit)
    }

    /// An array of tables (`[[cooling]]`), empty when absent.
    pub fn tables(&self, key: &str) -> Result<Vec<Table<'a, 'i>>, ProductError> {
        let Some(field) = self.get(key) else {
            return Ok(Vec::new());
        };
        let DeValue::Array(items) = field.value else {
            return Err(self.src.error(
                &field.span,
                format!(
                    "{} must be an array of tables (write [[{key}]]), found {}",
                    field.name,
                    value_kind(field.value)
                ),
            ));
        };
        items
            .iter()
            .enumerate()
            .map(|(i, item)| Field::item(&field.name, i, item).table(self.src))
            .collect()
    }
}

impl<'a, 'i> Field<'a, 'i> {
    fn item(name: &str, i: usize, item: &'a Spanned<DeValue<'i>>) -> Field<'a, 'i> {
        Field {
            value: item.get_ref(),
            span: item.span(),
            name: format!("{name}[{i}]"),
        }
    }

    fn wrong_type(&self, src: &Source<'_>, expected: &str) -> ProductError {
        src.error(
            &self.span,
            format!(
                "{} must be {expected}, found {}",
                self.name,
                value_kind(self.value)
            ),
        )
    }

    pub fn table(&self, src: &'a Source<'a>) -> Result<Table<'a, 'i>, ProductError> {
        match self.value {
            DeValue::Table(table) => Ok(Table {
                src,
                table,
                span: self.span.clone(),
                name: self.name.clone(),
            }),
            _ => Err(self.wrong_type(src, "a table")),
        }
    }

    pub fn array(&self, src: &Source<'_>) -> Result<&'a DeArray<'i>, ProductError> {
        match self.value {
            DeValue::Array(items) => Ok(items),
            _ => Err(self.wrong_type(src, "an array")),
        }
    }

    pub fn string(&self, src: &Source<'_>) -> Result<&'a str, ProductError> {
        match self.value {
            DeValue::String(s) => Ok(s.as_ref()),
            _ => Err(self.wrong_type(src, "a string")),
        }
    }

    pub fn boolean(&self, src: &Source<'_>) -> Result<bool, ProductError> {
        match self.value {
            DeValue::Boolean(b) => Ok(*b),
            _ => Err(self.wrong_type(src, "true or false")),
        }
    }

    /// A finite number; TOML integers are accepted as numbers.
    pub fn number(&self, src: &Source<'_>) -> Result<f64, ProductError> {
        let parsed = match self.value {
            DeValue::Integer(i) => {
                { i64::from_str_radix(&i.as_str().replace('_', ""), i.radix()).map(|v| v as f64) }
                    .ok()
            }
            DeValue::Float(f) => f.as_str().replace('_', "").parse::<f64>().ok(),
            _ => return Err(self.wrong_type(src, "a number")),
        };
        match parsed {
            Some(v) if v.is_finite() => Ok(v),
            _ => Err(src.error(
                &self.span,
                format!(
                    "{} must be a finite number, found {}",
                    self.name,
                    self.text()
                ),
            )),
        }
    }

    pub fn positive(&self, src: &Source<'_>, unit: &str) -> Result<f64, ProductError> {
        let v = self.number(src)?;
        if v > 0.0 {
            Ok(v)
        } else {
            Err(src.error(
                &self.span,
                format!("{} must be > 0{unit}, found {}", self.name, fmt_num(v)),
            ))
        }
    }

    fn text(&self) -> String {
        match self.value {
            DeValue::Integer(i) => i.to_string(),
            DeValue::Float(f) => f.to_string(),
            other => value_kind(other).to_string(),
        }
    }

    /// `len` finite numbers, exactly.
    pub fn numbers(&self, src: &Source<'_>, len: usize) -> Result<Vec<f64>, ProductError> {
        let items = self.array(src)?;
        if items.len() != len {
            return Err(src.error(
                &self.span,
                format!(
                    "{} must have exactly {len} numbers, found {}",
                    self.name,
                    items.len()
                ),
            ));
        }
        items
            .iter()
            .enumerate()
            .map(|(i, item)| Field::item(&self.name, i, item).number(src))
            .collect()
    }

    pub fn point(&self, src: &Source<'_>) -> Result<Point, ProductError> {
        let xy = self.numbers(src, 2)?;
        Ok([xy[0], xy[1]])
    }

    /// A ring as written: `[[x, y], ...]`.
    pub fn points(&self, src: &Source<'_>) -> Result<Vec<Point>, ProductError> {
        self.array(src)?
            .iter()
            .enumerate()
            .map(|(i, item)| Field::item(&self.name, i, item).point(src))
            .collect()
    }

    /// The items of an array, each with its span and name (`holes[1]`).
    pub fn items(&self, src: &Source<'_>) -> Result<Vec<Field<'a, 'i>>, ProductError> {
        Ok(self
            .array(src)?
            .iter()
            .enumerate()
            .map(|(i, item)| Field::item(&self.name, i, item))
            .collect())
    }
}
