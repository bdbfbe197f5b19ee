//! Empty stand-in for the crates.io `blas-src` crate.
//!
//! Clarabel names `blas_src` (`extern crate blas_src;`) so that a native BLAS gets
//! linked. The workspace's `blas` crate is written in Rust and links nothing, so this
//! crate deliberately contains no code: it only has to exist.
#![no_std]
#![forbid(unsafe_code)]
