//! sailstab's application layer: one typed request and one typed document
//! per command, shared by the command line (`crates/cli`) and the Python
//! module (`python/`), so that a default, a rule and an output contract
//! are written once and hold in both.
//!
//! Each command is a request type whose constructor holds every default
//! and every check (`TableRequest::new`, `SimulateRequest::new`, …), a
//! function that runs it, and a document type that derives `Serialize` and
//! `Deserialize` ([`document::Document`]): the JSON a front end writes is
//! read back by the same type. Long work reports its progress and stops
//! when asked ([`work::Work`]). Errors say what went wrong and of which kind
//! ([`error::AppError`]); the front ends map the kinds to exit statuses and
//! Python exceptions. The layer knows no flag parser, progress bar or
//! signal handler.
//!
//! ```
//! use sailstab_app::axis::{AxisRequest, Spacing};
//! use sailstab_app::sail::SailRequest;
//! use sailstab_app::table::{table, TableRequest};
//! use sailstab_app::work::Work;
//! let sail = SailRequest::new(None, Some("fig3a"), None, vec![])?;
//! let x = AxisRequest { name: "gamma".into(), from: 1e-3, to: 1.0, points: 31, spacing: Spacing::Log };
//! let doc = table(&TableRequest::new(sail, &x, false)?, &Work::quiet())?;
//! assert_eq!(doc.tracked.branches.len(), 6);
//! # Ok::<(), sailstab_app::error::AppError>(())
//! ```

pub mod analysis;
pub mod axis;
pub mod check;
pub mod coalescence;
pub mod design;
pub mod document;
pub mod eig;
pub mod ensemble;
pub mod ep;
pub mod error;
pub mod map;
pub mod optimize;
pub mod plot;
pub mod roots;
pub mod sail;
pub mod simulate;
pub mod sweep;
pub mod table;
pub mod trace;
pub mod units;
pub mod work;

pub use error::AppError;
