//! Black-box tests of the HTTP API against the real server on 127.0.0.1:0, each with a
//! fresh SQLite file. One binary, so it links once.

mod cli;
mod compare;
mod helpers;
mod jobs;
mod modal;
mod restart;
mod service;
mod simulations;
mod storage;
mod validation;
