//! Writers and readers of files and formats, and the pictures people look at. They know nothing
//! of physics: every file is written to a hidden temporary name and renamed into place when
//! complete ([`atomic`]), so a crash leaves no file that fails to parse.

pub mod atomic;
pub mod digest;
pub mod fault;
pub mod frames;
pub mod image;
pub mod journal;
pub mod layout;
pub mod lock;
pub mod manifest;
pub mod mcap;
pub mod pictures;
pub mod render;
pub mod space;
pub mod table;

pub use atomic::write_atomic;
pub use lock::DirLock;
pub use manifest::Manifest;
