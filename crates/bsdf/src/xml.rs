//! A small element tree over quick-xml that keeps byte offsets.
//!
//! WINDOW XML files are small enough (a few MB) to hold as a tree, and the
//! tree keeps, for every element, the offset of its start tag and of its
//! text, so that errors found later (a bad number deep inside
//! `<ScatteringData>`) can still name the byte where they are.
//! Namespaces are ignored (local names only), as Radiance's ezxml does.

use quick_xml::events::Event;
use quick_xml::Reader;

use crate::error::{BsdfError, ErrorKind};
use std::path::Path;

/// Deepest element nesting accepted (WINDOW files use about 6).
const MAX_DEPTH: usize = 64;

/// One XML element with its text and children.
#[derive(Debug, Clone, Default)]
pub struct Element {
    /// Local name (without namespace prefix).
    pub name: String,
    /// Byte offset of the start tag.
    pub offset: u64,
    /// Attributes as (local name, unescaped value).
    pub attrs: Vec<(String, String)>,
    /// Character data directly inside this element, concatenated.
    pub text: String,
    /// Byte offset where the text starts (the start tag's offset when none).
    pub text_offset: u64,
    /// Child elements in document order.
    pub children: Vec<Element>,
}

impl Element {
    /// First child with this local name (compared exactly, as Radiance's
    /// ezxml does; element values are compared case-insensitively elsewhere).
    pub fn child(&self, name: &str) -> Option<&Element> {
        self.children.iter().find(|c| c.name == name)
    }

    /// All children with this local name.
    pub fn children_named<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Element> + 'a {
        self.children.iter().filter(move |c| c.name == name)
    }

    /// Trimmed text of the first child with this name.
    pub fn child_text(&self, name: &str) -> Option<&str> {
        self.child(name).map(|c| c.text.trim())
    }

    /// An attribute's value.
    pub fn attr(&self, name: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }
}

fn xml_err(file: &Path, element: &str, offset: u64, msg: impl ToString) -> BsdfError {
    BsdfError::new(file, element, offset, ErrorKind::Xml(msg.to_string()))
}

/// Parses a whole document and returns its root element.
pub fn parse(file: &Path, src: &str) -> Result<Element, BsdfError> {
    let mut reader = Reader::from_str(src);
    reader.config_mut().check_end_names = true;
    let mut stack: Vec<Element> = Vec::new();
    let mut root: Option<Element> = None;
    loop {
        let pos = reader.buffer_position();
        let current = stack.last().map(|e| e.name.clone()).unwrap_or_default();
        let event = reader
            .read_event()
            .map_err(|e| xml_err(file, &current, reader.error_position(), e))?;
        match event {
            Event::Start(ref start) | Event::Empty(ref start) => {
                let is_empty = matches!(event, Event::Empty(_));
                let name = String::from_utf8_lossy(start.local_name().as_ref()).into_owned();
                if root.is_some() {
                    return Err(xml_err(file, &name, pos, "content after the root element"));
                }
                if stack.len() >= MAX_DEPTH {
                    return Err(xml_err(file, &name, pos, "elements nested too deeply"));
                }
                let mut attrs = Vec::new();
                for a in start.attributes() {
                    let a = a.map_err(|e| xml_err(file, &name, pos, e))?;
                    let key = String::from_utf8_lossy(a.key.local_name().as_ref()).into_owned();
                    let value = a
                        .unescape_value()
                        .map_err(|e| xml_err(file, &name, pos, e))?
                        .into_owned();
                    attrs.push((key, value));
                }
                let el = Element {
                    name,
                    offset: pos,
                    attrs,
                    text: String::new(),
                    text_offset: pos,
                    children: Vec::new(),
                };
                if is_empty {
                    match stack.last_mut() {
                        Some(parent) => parent.children.push(el),
                        None => root = Some(el),
                    }
                } else {
                    stack.push(el);
                }
            }
            Event::End(_) => {
                let Some(el) = stack.pop() else {
                    return Err(xml_err(file, "", pos, "unexpected end tag"));
                };
                match stack.last_mut() {
                    Some(parent) => parent.children.push(el),
                    None => root = Some(el),
                }
            }
            Event::Text(t) => {
                let s = t.decode().map_err(|e| xml_err(file, &current, pos, e))?;
                push_text(&mut stack, root.is_some(), file, pos, &s)?;
            }
            Event::CData(t) => {
                let s = t.decode().map_err(|e| xml_err(file, &current, pos, e))?;
                push_text(&mut stack, root.is_some(), file, pos, &s)?;
            }
            Event::GeneralRef(r) => {
                let s = if let Some(c) = r
                    .resolve_char_ref()
                    .map_err(|e| xml_err(file, &current, pos, e))?
                {
                    c.to_string()
                } else {
                    let name = r.decode().map_err(|e| xml_err(file, &current, pos, e))?;
                    match name.as_ref() {
                        "amp" => "&".to_string(),
                        "lt" => "<".to_string(),
                        "gt" => ">".to_string(),
                        "quot" => "\"".to_string(),
                        "apos" => "'".to_string(),
                        other => {
                            return Err(xml_err(
                                file,
                                &current,
                                pos,
                                format!("unknown entity &{other};"),
                            ))
                        }
                    }
                };
                push_text(&mut stack, root.is_some(), file, pos, &s)?;
            }
            Event::Eof => {
                if let Some(open) = stack.last() {
                    return Err(xml_err(
                        file,
                        &open.name,
                        pos,
                        format!("file ends inside <{}> (truncated?)", open.name),
                    ));
                }
                return root.ok_or_else(|| xml_err(file, "", pos, "no root element"));
            }
            Event::Comment(_) | Event::Decl(_) | Event::PI(_) | Event::DocType(_) => {}
        }
    }
}

fn push_text(
    stack: &mut [Element],
    after_root: bool,
    file: &Path,
    pos: u64,
    s: &str,
) -> Result<(), BsdfError> {
    match stack.last_mut() {
        Some(el) => {
            if el.text.is_empty() {
                el.text_offset = pos;
            }
            el.text.push_str(s);
            Ok(())
        }
        None if s.trim().is_empty() => Ok(()),
        None => Err(xml_err(
            file,
            "",
            pos,
            if after_root {
                "text after the root element"
            } else {
                "text before the root element"
            },
        )),
    }
}
