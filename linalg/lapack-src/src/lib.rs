//! Empty stand-in for the crates.io `lapack-src` crate.
//!
//! Clarabel names `lapack_src` (`extern crate lapack_src;`) so that a native LAPACK gets
//! linked. The workspace's `lapack` crate is written in Rust and links nothing, so this
//! crate deliberately contains no code: it only has to exist.
#![no_std]
#![forbid(unsafe_code)]
