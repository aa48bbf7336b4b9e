//! Writers. They know files and formats, nothing of physics: every file is written to a hidden
//! temporary name and renamed into place when complete ([`atomic`]), so a crash leaves no file that
//! fails to parse.

pub mod atomic;
pub mod digest;
pub mod image;
pub mod journal;
pub mod lock;
pub mod manifest;
pub mod mcap;
pub mod space;
pub mod table;

pub use atomic::write_atomic;
pub use lock::DirLock;
pub use manifest::Manifest;
