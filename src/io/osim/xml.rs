//! roxmltree helpers: property access with typed parsing and errors that carry file:line:column.

use super::{OsimError, Warning};
use crate::spatial::Vec3;
use roxmltree::{Document, Node};

/// Reading context: the file name, its document (for text positions) and collected warnings.
pub(crate) struct Ctx<'a, 'input> {
    pub file: String,
    pub doc: &'a Document<'input>,
    pub warnings: Vec<Warning>,
}

impl<'a, 'input> Ctx<'a, 'input> {
    pub fn new(file: impl Into<String>, doc: &'a Document<'input>) -> Self {
        Self {
            file: file.into(),
            doc,
            warnings: Vec::new(),
        }
    }

    /// 1-based (line, column) of a node's start.
    pub fn pos(&self, node: Node) -> (u32, u32) {
        text_pos(self.doc.input_text(), node.range().start)
    }

    /// An error about `node`.
    pub fn invalid(&self, node: Node, message: impl Into<String>) -> OsimError {
        let (line, column) = self.pos(node);
        OsimError::Invalid {
            file: self.file.clone(),
            line,
            column,
            element: describe(node),
            message: message.into(),
        }
    }

    /// An "unsupported" error about `node`.
    pub fn unsupported(&self, node: Node, message: impl Into<String>) -> OsimError {
        let (line, column) = self.pos(node);
        OsimError::Unsupported {
            file: self.file.clone(),
            line,
            column,
            element: describe(node),
            message: message.into(),
        }
    }

    /// Records a warning about `node`.
    pub fn warn(&mut self, node: Node, message: impl Into<String>) {
        let (line, column) = self.pos(node);
        self.warnings.push(Warning {
            file: self.file.clone(),
            line,
            column,
            element: describe(node),
            message: message.into(),
        });
    }

    /// Text of child property `tag`, trimmed; `None` if absent.
    pub fn text<'b>(
        &self,
        node: Node<'b, 'input>,
        tag: &str,
    ) -> Option<(Node<'b, 'input>, &'b str)> {
        child(node, tag).map(|c| (c, c.text().unwrap_or("").trim()))
    }

    /// Required text property.
    pub fn required_text<'b>(
        &self,
        node: Node<'b, 'input>,
        tag: &str,
    ) -> Result<(Node<'b, 'input>, &'b str), OsimError> {
        match self.text(node, tag) {
            Some((c, t)) if !t.is_empty() => Ok((c, t)),
            Some((c, _)) => Err(self.invalid(c, format!("<{tag}> is empty: give a value"))),
            None => Err(self.invalid(node, format!("missing property <{tag}>"))),
        }
    }

    /// Whitespace-separated numbers of a property node.
    pub fn numbers(&self, prop: Node, text: &str) -> Result<Vec<f64>, OsimError> {
        self.parse_numbers(prop, text, false)
    }

    /// Numbers of a property; NaN and finite values beyond ±[`crate::io::MAX_MAGNITUDE`] are
    /// errors, infinities too unless `unbounded` (control limits, coordinate ranges).
    fn parse_numbers(
        &self,
        prop: Node,
        text: &str,
        unbounded: bool,
    ) -> Result<Vec<f64>, OsimError> {
        let limit = crate::io::MAX_MAGNITUDE;
        text.split_whitespace()
            .map(|t| {
                let v = parse_f64(t).ok_or_else(|| {
                    self.invalid(prop, format!("'{}' is not a number", crate::io::excerpt(t)))
                })?;
                if v.is_nan() || (v.is_infinite() && !unbounded) {
                    return Err(self.invalid(
                        prop,
                        format!("{v} is not allowed here: give a finite number"),
                    ));
                }
                if v.is_finite() && v.abs() > limit {
                    return Err(self.invalid(
                        prop,
                        format!("{v:e} is beyond ±{limit:e}, more than any quantity of a model"),
                    ));
                }
                Ok(v)
            })
            .collect()
    }

    /// A control limit or one bound of a range: a number, `Inf` or `-Inf`, with a default.
    pub fn limit_or(&self, node: Node, tag: &str, default: f64) -> Result<f64, OsimError> {
        let Some((c, t)) = self.text(node, tag) else {
            return Ok(default);
        };
        let v = self.parse_numbers(c, t, true)?;
        if v.len() != 1 {
            return Err(self.invalid(c, format!("<{tag}> needs one number, found {}", v.len())));
        }
        Ok(v[0])
    }

    /// A `<range>` (two numbers, `Inf`/`-Inf` allowed).
    pub fn range(&self, node: Node, tag: &str) -> Result<Option<[f64; 2]>, OsimError> {
        let Some((c, t)) = self.text(node, tag) else {
            return Ok(None);
        };
        let v = self.parse_numbers(c, t, true)?;
        if v.len() != 2 {
            return Err(self.invalid(c, format!("<{tag}> needs 2 numbers, found {}", v.len())));
        }
        Ok(Some([v[0], v[1]]))
    }

    /// Optional scalar property.
    pub fn f64(&self, node: Node, tag: &str) -> Result<Option<f64>, OsimError> {
        let Some((c, t)) = self.text(node, tag) else {
            return Ok(None);
        };
        let v = self.numbers(c, t)?;
        if v.len() != 1 {
            return Err(self.invalid(c, format!("<{tag}> needs one number, found {}", v.len())));
        }
        Ok(Some(v[0]))
    }

    /// Scalar property with a default.
    pub fn f64_or(&self, node: Node, tag: &str, default: f64) -> Result<f64, OsimError> {
        Ok(self.f64(node, tag)?.unwrap_or(default))
    }

    /// Optional fixed-length numeric property.
    pub fn array<const N: usize>(
        &self,
        node: Node,
        tag: &str,
    ) -> Result<Option<[f64; N]>, OsimError> {
        let Some((c, t)) = self.text(node, tag) else {
            return Ok(None);
        };
        let v = self.numbers(c, t)?;
        if v.len() != N {
            return Err(self.invalid(c, format!("<{tag}> needs {N} numbers, found {}", v.len())));
        }
        let mut out = [0.0; N];
        out.copy_from_slice(&v);
        Ok(Some(out))
    }

    /// Optional 3-vector property.
    pub fn vec3(&self, node: Node, tag: &str) -> Result<Option<Vec3>, OsimError> {
        Ok(self
            .array::<3>(node, tag)?
            .map(|a| Vec3::new(a[0], a[1], a[2])))
    }

    /// 3-vector property with a default.
    pub fn vec3_or(&self, node: Node, tag: &str, default: Vec3) -> Result<Vec3, OsimError> {
        Ok(self.vec3(node, tag)?.unwrap_or(default))
    }

    /// Optional boolean property (`true`/`false`, any case, or 1/0).
    pub fn bool(&self, node: Node, tag: &str) -> Result<Option<bool>, OsimError> {
        let Some((c, t)) = self.text(node, tag) else {
            return Ok(None);
        };
        match t.to_ascii_lowercase().as_str() {
            "true" | "1" => Ok(Some(true)),
            "false" | "0" => Ok(Some(false)),
            _ => Err(self.invalid(c, format!("<{tag}> must be true or false, found '{t}'"))),
        }
    }

    /// Boolean property with a default.
    pub fn bool_or(&self, node: Node, tag: &str, default: bool) -> Result<bool, OsimError> {
        Ok(self.bool(node, tag)?.unwrap_or(default))
    }

    /// The `name` attribute, required.
    pub fn name<'b>(&self, node: Node<'b, 'input>) -> Result<&'b str, OsimError> {
        match node.attribute("name") {
            Some(n) if !n.trim().is_empty() => Ok(n),
            _ => Err(self.invalid(
                node,
                "missing name attribute: every OpenSim object needs a name",
            )),
        }
    }
}

/// Parses a number as OpenSim writes it (also `Inf`, `-Inf`, `NaN`).
pub(crate) fn parse_f64(t: &str) -> Option<f64> {
    t.parse::<f64>().ok()
}

/// First child element named `tag`.
pub(crate) fn child<'b, 'input>(node: Node<'b, 'input>, tag: &str) -> Option<Node<'b, 'input>> {
    node.children()
        .find(|c| c.is_element() && c.tag_name().name() == tag)
}

/// Child elements.
pub(crate) fn elements<'b, 'input>(
    node: Node<'b, 'input>,
) -> impl Iterator<Item = Node<'b, 'input>> {
    node.children().filter(|c| c.is_element())
}

/// The members of an OpenSim Set (`<objects>` children) or list property (direct children).
pub(crate) fn set_members<'b, 'input>(node: Node<'b, 'input>) -> Vec<Node<'b, 'input>> {
    match child(node, "objects") {
        Some(objects) => elements(objects).collect(),
        None => elements(node)
            .filter(|c| c.tag_name().name() != "groups")
            .collect(),
    }
}

/// `<Tag name="...">` for messages.
pub(crate) fn describe(node: Node) -> String {
    match node.attribute("name") {
        Some(n) => format!("<{} name=\"{n}\">", node.tag_name().name()),
        None => format!("<{}>", node.tag_name().name()),
    }
}

/// 1-based (line, column) of byte `pos` of `text`, as roxmltree's `Document::text_pos_at`
/// counts them (lines by `\n`, columns in characters), with the lines counted 64 bytes at a
/// time into a `u8` (a loop the compiler vectorises; a plain filter-and-count is not): a
/// warning about an element near the end of a 235 kB model cost 0.4 M instructions by
/// roxmltree's byte-by-byte count, 1.0 M by `filter().count()`, ≈ 0.06 M so.
fn text_pos(text: &str, pos: usize) -> (u32, u32) {
    let end = pos.min(text.len());
    let head = &text.as_bytes()[..end];
    let mut chunks = head.chunks_exact(64);
    let mut row = 1u32;
    for c in &mut chunks {
        row += u32::from(c.iter().fold(0u8, |n, &b| n + u8::from(b == b'\n')));
    }
    row += chunks.remainder().iter().filter(|&&b| b == b'\n').count() as u32;
    let line_start = head.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    let col = 1 + text[line_start..end].chars().count() as u32;
    (row, col)
}

#[cfg(test)]
mod tests {
    use super::text_pos;

    #[test]
    fn text_positions_are_roxmltrees() {
        let long = "x".repeat(150);
        let text = format!(
            "<?xml version=\"1.0\"?>\n<a>\n  <b x=\"é\"/><c>ü€</c>\n\n\t<d/>\n<e>{long}</e>\n{}<f/></a>",
            "\n".repeat(70)
        );
        let text = text.as_str();
        let doc = roxmltree::Document::parse(text).unwrap();
        for node in doc.descendants() {
            for pos in [node.range().start, node.range().end] {
                let p = doc.text_pos_at(pos);
                assert_eq!(text_pos(text, pos), (p.row, p.col), "at byte {pos}");
            }
        }
        let p = doc.text_pos_at(text.len() + 10);
        assert_eq!(text_pos(text, text.len() + 10), (p.row, p.col));
    }
}
