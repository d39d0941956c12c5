//! A pre-pass over the URDF text with quick-xml: element positions (line, column) for error
//! messages, and which links declare an `<inertial>` (urdf-rs silently defaults a missing one to
//! zero mass, so "absent" and "mass 0" would otherwise look the same).

use std::collections::HashMap;

use quick_xml::events::Event;
use quick_xml::Reader;

use crate::error::Position;

/// Most `<link>` (and most `<joint>`) elements a URDF may have. Arms have tens; a URDF with
/// thousands is refused instead of building a model whose mass matrix alone would fill memory.
pub const MAX_LINKS: usize = 1000;

/// Deepest element nesting accepted (URDF needs 5; the limit keeps the parsers' recursion
/// bounded on hostile input).
pub const MAX_DEPTH: usize = 64;

/// What the scan found.
#[derive(Debug, Default, Clone)]
pub(crate) struct XmlScan {
    pub links: HashMap<String, Position>,
    pub joints: HashMap<String, Position>,
    /// Links that contain an `<inertial>` element.
    pub links_with_inertial: HashMap<String, bool>,
}

/// Byte offset to 1-based line and column.
pub(crate) fn position_of(text: &str, offset: usize) -> Position {
    let offset = offset.min(text.len());
    let before = text.get(..offset).unwrap_or("");
    let line = before.matches('\n').count() + 1;
    let column = match before.rfind('\n') {
        Some(i) => offset - i,
        None => offset + 1,
    };
    Position { line, column }
}

/// [`position_of`] for increasing offsets in linear total time (a scan that restarted the line
/// count at every element would be quadratic in the file size).
struct LineCursor {
    offset: usize,
    line: usize,
    line_start: usize,
}

impl LineCursor {
    fn at(&mut self, text: &str, offset: usize) -> Position {
        let offset = offset.min(text.len());
        if offset < self.offset {
            return position_of(text, offset);
        }
        let bytes = &text.as_bytes()[self.offset..offset];
        for (i, b) in bytes.iter().enumerate() {
            if *b == b'\n' {
                self.line += 1;
                self.line_start = self.offset + i + 1;
            }
        }
        self.offset = offset;
        Position {
            line: self.line,
            column: offset - self.line_start + 1,
        }
    }
}

/// Scans `text`; on malformed XML returns the parser message and position. Refuses more than
/// [`MAX_LINKS`] links or joints and elements nested deeper than [`MAX_DEPTH`] before anything
/// else reads the file.
pub(crate) fn scan(text: &str) -> Result<XmlScan, (String, Position)> {
    let mut reader = Reader::from_str(text);
    let mut cursor = LineCursor {
        offset: 0,
        line: 1,
        line_start: 0,
    };
    let mut out = XmlScan::default();
    // stack of element names, and the enclosing link name
    let mut stack: Vec<Vec<u8>> = Vec::new();
    let mut current_link: Option<String> = None;
    let mut saw_robot = false;
    let (mut n_links, mut n_joints) = (0usize, 0usize);
    loop {
        let start = reader.buffer_position() as usize;
        let event = reader.read_event().map_err(|e| {
            let pos = position_of(text, reader.error_position() as usize);
            (e.to_string(), pos)
        })?;
        match event {
            Event::Start(ref e) | Event::Empty(ref e) => {
                let is_empty = matches!(event, Event::Empty(_));
                let tag = e.name().as_ref().to_vec();
                let name = e
                    .try_get_attribute("name")
                    .ok()
                    .flatten()
                    .and_then(|a| a.unescape_value().ok().map(|v| v.into_owned()));
                // first non-whitespace offset of the tag
                let mut pos = || cursor.at(text, start + leading_ws(text, start));
                let depth = stack.len();
                if depth >= MAX_DEPTH {
                    return Err((
                        format!("elements nested deeper than {MAX_DEPTH} levels"),
                        pos(),
                    ));
                }
                if matches!(tag.as_slice(), b"link" | b"joint") && depth == 1 {
                    let count = if tag.as_slice() == b"link" {
                        &mut n_links
                    } else {
                        &mut n_joints
                    };
                    *count += 1;
                    if *count > MAX_LINKS {
                        return Err((
                            format!("more than {MAX_LINKS} <link> or <joint> elements (the limit)"),
                            pos(),
                        ));
                    }
                }
                match tag.as_slice() {
                    b"robot" if depth == 0 => saw_robot = true,
                    b"link" if depth == 1 => {
                        if let Some(n) = &name {
                            let pos = pos();
                            out.links.insert(n.clone(), pos);
                            out.links_with_inertial.insert(n.clone(), false);
                            if !is_empty {
                                current_link = Some(n.clone());
                            }
                        }
                    }
                    b"joint" if depth == 1 => {
                        if let Some(n) = &name {
                            out.joints.insert(n.clone(), pos());
                        }
                    }
                    b"inertial" if depth == 2 => {
                        if let Some(l) = &current_link {
                            out.links_with_inertial.insert(l.clone(), true);
                        }
                    }
                    _ => {}
                }
                if !is_empty {
                    stack.push(tag);
                }
            }
            Event::End(_) => {
                let closed = stack.pop();
                if closed.as_deref() == Some(b"link".as_slice()) && stack.len() == 1 {
                    current_link = None;
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    if !stack.is_empty() {
        return Err((
            format!(
                "unclosed element <{}>",
                String::from_utf8_lossy(stack.last().map(|v| v.as_slice()).unwrap_or(b""))
            ),
            position_of(text, text.len()),
        ));
    }
    if !saw_robot {
        return Err((
            "no <robot> root element".to_string(),
            Position { line: 1, column: 1 },
        ));
    }
    Ok(out)
}

fn leading_ws(text: &str, start: usize) -> usize {
    text.get(start..)
        .map(|rest| rest.len() - rest.trim_start().len())
        .unwrap_or(0)
}
