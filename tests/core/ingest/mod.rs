//! The Tracker parser against one fixture per variant, the shared samples and every
//! rejection.

mod common;
mod rejections;
mod shared_samples;
mod variants;
