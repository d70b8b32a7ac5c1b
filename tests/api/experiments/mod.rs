//! Experiments: Tracker uploads that are stored or refused, and simulated runs analysed
//! like them.

mod rejections;
mod simulated;
mod uploads;
