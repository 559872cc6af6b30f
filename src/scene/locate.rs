//! Finds where a key path (`sheet.area`, `porous.fit_points[1]`) stands in the scene text, so that a
//! range error can name its line and column like a syntax error does.

use crate::error::{FieldError, LocatedFieldError};
use toml_edit::{Document, InlineTable, Item, Table, Value};

/// 1-based line and column of a byte offset.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

pub fn locate_all(text: &str, errs: Vec<FieldError>) -> Vec<LocatedFieldError> {
    let doc = Document::parse(text.to_string()).ok();
    errs.into_iter()
        .map(|field| {
            let location = doc.as_ref().and_then(|d| span_of(d.as_item(), &field.path)).map(|o| line_column(text, o));
            LocatedFieldError { field, location }
        })
        .collect()
}

/// Where the walk down a key path stands: a table, an inline table, or a plain value.
#[derive(Clone, Copy)]
enum Cursor<'a> {
    Table(&'a Table),
    Inline(&'a InlineTable),
    Item(&'a Item),
    Value(&'a Value),
}

impl<'a> Cursor<'a> {
    fn of_item(item: &'a Item) -> Self {
        match item {
            Item::Table(t) => Cursor::Table(t),
            Item::Value(Value::InlineTable(t)) => Cursor::Inline(t),
            other => Cursor::Item(other),
        }
    }

    fn of_value(value: &'a Value) -> Self {
        match value {
            Value::InlineTable(t) => Cursor::Inline(t),
            other => Cursor::Value(other),
        }
    }

    fn child(self, key: &str) -> Option<(Cursor<'a>, Option<usize>)> {
        match self {
            Cursor::Table(t) => t.get(key).map(|i| (Cursor::of_item(i), i.span().map(|s| s.start))),
            Cursor::Inline(t) => t.get(key).map(|v| (Cursor::of_value(v), v.span().map(|s| s.start))),
            _ => None,
        }
    }

    fn index(self, i: usize) -> Option<(Cursor<'a>, Option<usize>)> {
        match self {
            Cursor::Item(Item::ArrayOfTables(a)) => a.get(i).map(|t| (Cursor::Table(t), t.span().map(|s| s.start))),
            Cursor::Item(Item::Value(Value::Array(a))) | Cursor::Value(Value::Array(a)) => {
                a.get(i).map(|v| (Cursor::of_value(v), v.span().map(|s| s.start)))
            }
            _ => None,
        }
    }
}

/// Byte offset of the value at `path`, or of the deepest part of the path that exists.
fn span_of(root: &Item, path: &str) -> Option<usize> {
    let mut cursor = Cursor::of_item(root);
    let mut found = None;
    for seg in path.split('.') {
        let (key, index) = match seg.split_once('[') {
            Some((k, rest)) => (k, rest.trim_end_matches(']').parse::<usize>().ok()),
            None => (seg, None),
        };
        let Some((next, at)) = cursor.child(key) else { break };
        (cursor, found) = (next, at.or(found));
        if let Some(i) = index {
            let Some((next, at)) = cursor.index(i) else { break };
            (cursor, found) = (next, at.or(found));
        }
    }
    found
}
