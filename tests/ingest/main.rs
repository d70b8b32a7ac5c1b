//! The Tracker parser against one fixture per variant, the shared samples and every
//! rejection (one test binary).

mod common;
mod rejections;
mod shared_samples;
mod variants;
