//! What a command returns: a typed document ([`Document`]) that derives
//! `Serialize` and `Deserialize` (its JSON form, read back by the same type),
//! writes a readable form (`Display`), and where it is a table, CSV rows;
//! and the formats a front end may ask for ([`Format`]).

use serde::de::DeserializeOwned;
use serde::Serialize;
use std::fmt::Display;
use std::io::{self, Write};

/// Output formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Readable text
    Text,
    /// JSON (`sailstab roots`: one object per polynomial and line)
    Json,
    /// CSV rows (the tables: `roots`, `table`, `map`, a time series)
    Csv,
    /// A markdown table (`check`)
    Markdown,
}

impl Format {
    pub const ALL: [Format; 4] = [Format::Text, Format::Json, Format::Csv, Format::Markdown];

    pub fn name(self) -> &'static str {
        match self {
            Format::Text => "text",
            Format::Json => "json",
            Format::Csv => "csv",
            Format::Markdown => "markdown",
        }
    }

    /// The format called `name`.
    pub fn from_name(name: &str) -> Option<Format> {
        Format::ALL.into_iter().find(|f| f.name() == name)
    }

    /// The format a file name's extension names (`.json`, `.csv`, `.md`,
    /// `.txt`), if any.
    pub fn from_extension(path: &std::path::Path) -> Option<Format> {
        match path.extension()?.to_str()? {
            "json" => Some(Format::Json),
            "csv" => Some(Format::Csv),
            "md" => Some(Format::Markdown),
            "txt" => Some(Format::Text),
            _ => None,
        }
    }
}

/// A command's result: JSON through `Serialize` (and back through
/// `Deserialize`), text through `Display`, and the other formats where the
/// document has them.
pub trait Document: Serialize + DeserializeOwned + Display {
    /// The formats the document can be written in, the default first.
    const FORMATS: &'static [Format] = &[Format::Text, Format::Json];

    /// Writes the JSON form (one document and a newline).
    fn write_json(&self, w: &mut dyn Write) -> io::Result<()> {
        serde_json::to_writer(&mut *w, self)?;
        w.write_all(b"\n")
    }

    /// Writes the readable form.
    fn write_text(&self, w: &mut dyn Write) -> io::Result<()> {
        write!(w, "{self}")
    }

    /// Writes the CSV form, for a document that lists [`Format::Csv`].
    fn write_csv(&self, _w: &mut dyn Write) -> io::Result<()> {
        Err(io::Error::other("no CSV form"))
    }

    /// Writes the markdown form, for a document that lists
    /// [`Format::Markdown`].
    fn write_markdown(&self, _w: &mut dyn Write) -> io::Result<()> {
        Err(io::Error::other("no markdown form"))
    }

    /// Writes the document in `format`.
    fn write(&self, format: Format, w: &mut dyn Write) -> io::Result<()> {
        match format {
            Format::Text => self.write_text(w),
            Format::Json => self.write_json(w),
            Format::Csv => self.write_csv(w),
            Format::Markdown => self.write_markdown(w),
        }
    }
}

/// "1 event", "2 events".
pub fn count(n: usize, noun: &str) -> String {
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}

/// Appends the shortest round-trip digits of `x` (Żmij, the `zmij` crate).
pub(crate) fn push_num(s: &mut Vec<u8>, buf: &mut zmij::Buffer, x: f64) -> std::ops::Range<usize> {
    let a = s.len();
    s.extend_from_slice(buf.format(x).as_bytes());
    a..s.len()
}

/// A writer of a document's CSV form over `w` (`csv`: a field quoted
/// where it needs it, a record ended by `\n`), its rows serialised from
/// typed records: the one writer of every table the tool writes.
pub(crate) fn csv_writer(w: &mut dyn Write) -> csv::Writer<&mut dyn Write> {
    csv::WriterBuilder::new().from_writer(w)
}

/// A CSV writer's error as the I/O error the documents' writers return.
pub(crate) fn csv_error(e: csv::Error) -> io::Error {
    match e.into_kind() {
        csv::ErrorKind::Io(e) => e,
        other => io::Error::other(format!("{other:?}")),
    }
}

/// `x` in the shortest digits that read back to it (Żmij), as a CSV field.
pub(crate) fn csv_num<S: serde::Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(zmij::Buffer::new().format(*x))
}

/// [`csv_num`] for a value that may be absent (an empty field).
pub(crate) fn csv_opt_num<S: serde::Serializer>(x: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
    match x {
        Some(x) => csv_num(x, s),
        None => s.serialize_str(""),
    }
}

/// A reader of the CSV form a document wrote (`csv`, with serde) and its
/// header: the one header convention of every table the tool writes.
pub(crate) fn csv_reader(text: &str) -> Result<(csv::Reader<&[u8]>, Vec<String>), String> {
    let mut rdr = csv::ReaderBuilder::new().from_reader(text.as_bytes());
    let header = rdr
        .headers()
        .map_err(|e| e.to_string())?
        .iter()
        .map(String::from)
        .collect();
    Ok((rdr, header))
}
