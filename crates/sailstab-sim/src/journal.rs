//! The files of an ensemble's records, one JSON object per line: a header
//! line naming the kind of file, the settings and their hash, then one
//! [`Record`] per line, each carrying the hash too.
//!
//! - A **journal** (`--trajectories`) is appended to and flushed as each
//!   trajectory finishes, so that a run killed at any moment loses at most
//!   the line being written: [`Journal::resume`] reads it back, checks the
//!   hash, drops a torn last line (cutting the file back to the last whole
//!   line) and says which jobs are done.
//! - A **shard** file holds the records of the jobs j with j mod N = I − 1
//!   of a run with `--shard I/N`, in job order, written whole;
//!   [`read_shards`] checks a set of them for one settings hash, one N, every
//!   I exactly once and every record present, and returns all records.

use crate::ensemble::Record;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Seek, Write};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// The journal's format version (its header's `sailstab_trajectories`).
pub const JOURNAL_VERSION: u32 = 1;
/// The shard file's format version (its header's `sailstab_shard`).
pub const SHARD_VERSION: u32 = 1;

/// What is wrong with a journal or shard file.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum JournalError {
    /// The file's content is not what it should be (bad input).
    #[error("{path}: {why}")]
    Invalid { path: PathBuf, why: String },
    /// Reading or writing failed.
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
}

fn invalid(path: &Path, why: impl Into<String>) -> JournalError {
    JournalError::Invalid {
        path: path.to_path_buf(),
        why: why.into(),
    }
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> JournalError + '_ {
    move |source| JournalError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// The settings as JSON (keys sorted).
fn as_json(settings: &impl Serialize) -> Value {
    serde_json::to_value(settings).unwrap_or(Value::Null)
}

/// A 64-bit FNV-1a hash of the settings' compact JSON (keys sorted), in
/// hexadecimal: the same settings give the same hash on every machine.
pub fn settings_hash(settings: &impl Serialize) -> String {
    let text = as_json(settings).to_string();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

#[derive(Serialize, Deserialize)]
struct JournalHeader {
    sailstab_trajectories: u32,
    hash: String,
    settings: Value,
}

#[derive(Serialize, Deserialize)]
struct ShardHeader {
    sailstab_shard: u32,
    hash: String,
    settings: Value,
    /// [I, N].
    shard: [usize; 2],
    /// The number of records that follow.
    records: usize,
}

#[derive(Serialize, Deserialize)]
struct Line {
    hash: String,
    #[serde(flatten)]
    record: Record,
}

/// A record as one line (with its newline).
fn line(hash: &str, record: &Record) -> String {
    let mut s = serde_json::to_string(&Line {
        hash: hash.to_string(),
        record: record.clone(),
    })
    .unwrap_or_default();
    s.push('\n');
    s
}

/// An open journal, appended to record by record.
#[derive(Debug)]
pub struct Journal {
    path: PathBuf,
    file: File,
    hash: String,
}

impl Journal {
    /// Starts a new journal at `path` (which must not exist, or be empty:
    /// an existing journal is continued with [`Journal::resume`] or
    /// removed first).
    pub fn create(path: &Path, settings: &impl Serialize) -> Result<Journal, JournalError> {
        if std::fs::metadata(path).is_ok_and(|m| m.len() > 0) {
            return Err(invalid(
                path,
                "exists; continue it with --resume, or remove it",
            ));
        }
        let hash = settings_hash(settings);
        let mut file = File::create(path).map_err(io(path))?;
        let header = JournalHeader {
            sailstab_trajectories: JOURNAL_VERSION,
            hash: hash.clone(),
            settings: as_json(settings),
        };
        let mut text = serde_json::to_string(&header).unwrap_or_default();
        text.push('\n');
        file.write_all(text.as_bytes()).map_err(io(path))?;
        file.sync_all().map_err(io(path))?;
        Ok(Journal {
            path: path.to_path_buf(),
            file,
            hash,
        })
    }

    /// Reopens the journal at `path` for `settings`: its records, and the
    /// journal positioned to append. A file that is not a journal, or one
    /// of other settings, is an error; a torn last line is dropped and cut
    /// off. A missing or empty file starts a new journal.
    pub fn resume(
        path: &Path,
        settings: &impl Serialize,
    ) -> Result<(Journal, Vec<Record>), JournalError> {
        if !std::fs::metadata(path).is_ok_and(|m| m.len() > 0) {
            return Ok((Journal::create(path, settings)?, Vec::new()));
        }
        let hash = settings_hash(settings);
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .open(path)
            .map_err(io(path))?;
        let mut reader = BufReader::new(&mut file);
        let mut text = String::new();
        let mut good_end: u64 = 0;
        let mut records = Vec::new();
        let mut first = true;
        let mut number = 0;
        loop {
            text.clear();
            let n = reader.read_line(&mut text).map_err(io(path))?;
            if n == 0 {
                break;
            }
            number += 1;
            let whole = text.ends_with('\n');
            if first {
                let header: JournalHeader = serde_json::from_str(text.trim_end())
                    .ok()
                    .filter(|_| whole)
                    .ok_or_else(|| invalid(path, "not a sailstab trajectories file"))?;
                if header.sailstab_trajectories != JOURNAL_VERSION {
                    return Err(invalid(
                        path,
                        format!(
                            "a trajectories file of format {}, not {JOURNAL_VERSION}",
                            header.sailstab_trajectories
                        ),
                    ));
                }
                if header.hash != hash {
                    return Err(invalid(
                        path,
                        format!(
                            "written for other settings (hash {}, these are {hash}); \
                             resume with the same options, or start a new file",
                            header.hash
                        ),
                    ));
                }
                first = false;
                good_end += n as u64;
                continue;
            }
            match serde_json::from_str::<Line>(text.trim_end()) {
                Ok(l) if whole => {
                    if l.hash != hash {
                        return Err(invalid(
                            path,
                            format!("line {number} belongs to other settings"),
                        ));
                    }
                    records.push(l.record);
                    good_end += n as u64;
                }
                // The last line, torn by an interruption: dropped.
                _ if !whole => break,
                _ => {
                    return Err(invalid(
                        path,
                        format!("line {number} is not a trajectory record"),
                    ))
                }
            }
        }
        drop(reader);
        file.set_len(good_end).map_err(io(path))?;
        file.seek(std::io::SeekFrom::End(0)).map_err(io(path))?;
        Ok((
            Journal {
                path: path.to_path_buf(),
                file,
                hash,
            },
            records,
        ))
    }

    /// Appends `record` as one line, written and flushed at once.
    pub fn append(&mut self, record: &Record) -> Result<(), JournalError> {
        let path = self.path.clone();
        self.file
            .write_all(line(&self.hash, record).as_bytes())
            .map_err(io(&path))?;
        self.file.flush().map_err(io(&path))
    }
}

/// Writes a shard file's text for shard `shard` = (I, N): the header and
/// `records` (all of the shard's jobs) in job order.
pub fn write_shard(
    w: &mut dyn Write,
    settings: &impl Serialize,
    shard: (usize, usize),
    records: &[Record],
) -> std::io::Result<()> {
    let hash = settings_hash(settings);
    let mut sorted: Vec<&Record> = records.iter().collect();
    sorted.sort_by_key(|r| r.job);
    let header = ShardHeader {
        sailstab_shard: SHARD_VERSION,
        hash: hash.clone(),
        settings: as_json(settings),
        shard: [shard.0, shard.1],
        records: sorted.len(),
    };
    serde_json::to_writer(&mut *w, &header)?;
    w.write_all(b"\n")?;
    for r in sorted {
        w.write_all(line(&hash, r).as_bytes())?;
    }
    Ok(())
}

/// The jobs of shard (I, N) among `jobs`: j mod N = I − 1.
pub fn shard_jobs(jobs: usize, shard: (usize, usize)) -> Vec<usize> {
    (shard.0 - 1..jobs).step_by(shard.1).collect()
}

/// Reads shard files: their settings (all the same, read as `S`), and the
/// records of every job exactly once, checked against `jobs_of(settings)`
/// (the number of jobs the settings make).
pub fn read_shards<S: DeserializeOwned>(
    paths: &[PathBuf],
    jobs_of: impl Fn(&S) -> Result<usize, String>,
) -> Result<(S, Vec<Record>), JournalError> {
    let mut common: Option<(PathBuf, String, Value, usize)> = None;
    let mut seen: Vec<Option<PathBuf>> = Vec::new();
    let mut records = Vec::new();
    for path in paths {
        let file = File::open(path).map_err(io(path))?;
        let mut lines = BufReader::new(file).lines();
        let first = lines
            .next()
            .transpose()
            .map_err(io(path))?
            .ok_or_else(|| invalid(path, "empty, not a sailstab shard file"))?;
        let header: ShardHeader =
            serde_json::from_str(&first).map_err(|_| invalid(path, "not a sailstab shard file"))?;
        if header.sailstab_shard != SHARD_VERSION {
            return Err(invalid(path, "a shard file of another format version"));
        }
        let [i, n] = header.shard;
        if n == 0 || i == 0 || i > n {
            return Err(invalid(path, format!("shard {i}/{n} is not a shard")));
        }
        match &common {
            None => {
                seen = vec![None; n];
                common = Some((
                    path.clone(),
                    header.hash.clone(),
                    header.settings.clone(),
                    n,
                ));
            }
            Some((p0, h0, _, n0)) => {
                if *h0 != header.hash {
                    return Err(invalid(
                        path,
                        format!(
                            "has other settings than {} (hash {} against {h0})",
                            p0.display(),
                            header.hash
                        ),
                    ));
                }
                if *n0 != n {
                    return Err(invalid(
                        path,
                        format!("is a shard of {n}, {} one of {n0}", p0.display()),
                    ));
                }
            }
        }
        if let Some(other) = &seen[i - 1] {
            return Err(invalid(
                path,
                format!("shard {i}/{n} is also given as {}", other.display()),
            ));
        }
        seen[i - 1] = Some(path.clone());
        let mut count = 0;
        for (k, l) in lines.enumerate() {
            let l = l.map_err(io(path))?;
            let line: Line = serde_json::from_str(&l)
                .map_err(|_| invalid(path, format!("line {} is not a trajectory record", k + 2)))?;
            if line.hash != header.hash {
                return Err(invalid(
                    path,
                    format!("line {} belongs to other settings", k + 2),
                ));
            }
            if line.record.job % n != i - 1 {
                return Err(invalid(
                    path,
                    format!("job {} does not belong to shard {i}/{n}", line.record.job),
                ));
            }
            records.push(line.record);
            count += 1;
        }
        if count != header.records {
            return Err(invalid(
                path,
                format!(
                    "{count} records, its header says {}: cut short",
                    header.records
                ),
            ));
        }
    }
    let Some((p0, _, settings, n)) = common else {
        return Err(invalid(Path::new("merge"), "no shard files given"));
    };
    let missing: Vec<String> = (1..=n)
        .filter(|&i| seen[i - 1].is_none())
        .map(|i| format!("{i}/{n}"))
        .collect();
    if !missing.is_empty() {
        // Named by what was given, not by one of the files given.
        let given: Vec<String> = seen
            .iter()
            .enumerate()
            .filter_map(|(i, p)| {
                p.as_ref()
                    .map(|p| format!("{}/{n} in {}", i + 1, p.display()))
            })
            .collect();
        return Err(invalid(
            Path::new("merge"),
            format!(
                "shards missing: {} (given: {})",
                missing.join(", "),
                given.join(", ")
            ),
        ));
    }
    let settings: S = serde_json::from_value(settings).map_err(|e| {
        invalid(
            &p0,
            format!("its settings are not ones this version of sailstab writes ({e})"),
        )
    })?;
    let jobs = jobs_of(&settings).map_err(|e| invalid(&p0, e))?;
    records.sort_by_key(|r| r.job);
    for (k, r) in records.iter().enumerate() {
        if r.job != k {
            let why = if r.job < k {
                format!("job {} appears twice", r.job)
            } else {
                format!("job {k} is missing")
            };
            return Err(invalid(&p0, why));
        }
    }
    if records.len() != jobs {
        return Err(invalid(
            &p0,
            format!("{} records for {jobs} jobs", records.len()),
        ));
    }
    Ok((settings, records))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(job: usize) -> Record {
        Record {
            job,
            group: job / 3,
            ic: job % 3,
            init: vec![0.1 * job as f64, -0.05],
            outcome: crate::dop853::OutcomeKind::Completed,
            steps: 100 + job,
            rhs_evaluations: 1600 + job,
            values: vec![Some(1.0 / (job + 1) as f64), None],
            flags: vec![None, Some(crate::damping::Flag::HorizonTooShort)],
        }
    }

    fn tmp(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("sailstab-journal-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    #[test]
    fn a_torn_journal_resumes_with_its_whole_lines() {
        let settings = serde_json::json!({"t_end": 100.0, "vary": ["gamma"]});
        let path = tmp("torn.jsonl");
        let _ = std::fs::remove_file(&path);
        let mut j = Journal::create(&path, &settings).unwrap();
        for k in 0..4 {
            j.append(&record(k)).unwrap();
        }
        drop(j);
        // A kill mid-write: half a line at the end.
        let full = std::fs::read_to_string(&path).unwrap();
        let mut f = OpenOptions::new().append(true).open(&path).unwrap();
        let torn = line("x", &record(9));
        f.write_all(&torn.as_bytes()[..torn.len() / 2]).unwrap();
        drop(f);
        let (mut j, records) = Journal::resume(&path, &settings).unwrap();
        assert_eq!(records, (0..4).map(record).collect::<Vec<_>>());
        assert_eq!(std::fs::read_to_string(&path).unwrap(), full);
        j.append(&record(4)).unwrap();
        drop(j);
        let (_, records) = Journal::resume(&path, &settings).unwrap();
        assert_eq!(records.len(), 5);
        // Other settings, or not a journal at all: errors.
        let other = serde_json::json!({"t_end": 200.0, "vary": ["gamma"]});
        let e = Journal::resume(&path, &other).unwrap_err().to_string();
        assert!(e.contains("other settings"), "{e}");
        assert!(Journal::create(&path, &settings).is_err());
        let not_ours = tmp("not-ours.txt");
        std::fs::write(&not_ours, "t,x\n0,1\n").unwrap();
        let e = Journal::resume(&not_ours, &settings)
            .unwrap_err()
            .to_string();
        assert!(e.contains("not a sailstab trajectories file"), "{e}");
    }

    #[test]
    fn shards_merge_only_when_complete_and_consistent() {
        let settings = serde_json::json!({"jobs": 7});
        let jobs_of = |_: &Value| Ok(7);
        let write = |name: &str, s: (usize, usize), settings: &Value| {
            let recs: Vec<Record> = shard_jobs(7, s).into_iter().map(record).collect();
            let mut buf = Vec::new();
            write_shard(&mut buf, settings, s, &recs).unwrap();
            let p = tmp(name);
            std::fs::write(&p, buf).unwrap();
            p
        };
        let a = write("s1.jsonl", (1, 3), &settings);
        let b = write("s2.jsonl", (2, 3), &settings);
        let c = write("s3.jsonl", (3, 3), &settings);
        let (_, records): (Value, _) =
            read_shards(&[c.clone(), a.clone(), b.clone()], jobs_of).unwrap();
        assert_eq!(records, (0..7).map(record).collect::<Vec<_>>());
        let err = |paths: &[PathBuf]| read_shards(paths, jobs_of).unwrap_err().to_string();
        let e = err(&[a.clone(), b.clone()]);
        assert!(
            e.starts_with("merge: shards missing: 3/3 (given: 1/3 in "),
            "{e}"
        );
        assert!(!e.starts_with(&a.display().to_string()), "{e}");
        assert!(err(&[a.clone(), a.clone(), b.clone()]).contains("also given"));
        let d = write("other.jsonl", (3, 3), &serde_json::json!({"jobs": 8}));
        assert!(err(&[a.clone(), b.clone(), d]).contains("other settings"));
        let e = write("of4.jsonl", (3, 4), &settings);
        assert!(err(&[a.clone(), b.clone(), e]).contains("shard of 4"));
        // Cut short.
        let text = std::fs::read_to_string(&c).unwrap();
        let cut = tmp("cut.jsonl");
        std::fs::write(&cut, &text[..text.rfind("{\"hash").unwrap()]).unwrap();
        assert!(err(&[a, b, cut]).contains("cut short"));
    }
}
