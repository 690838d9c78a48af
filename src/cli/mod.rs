//! The command line, split as ripgrep splits its flags: [`args`] (what clap parsed),
//! [`request`] (checked and turned into library requests), [`commands`] (run them),
//! [`print`] (say what happened); [`volume`] runs the same commands on 3D input.

pub mod args;
pub mod commands;
pub mod print;
pub mod request;
pub mod volume;
