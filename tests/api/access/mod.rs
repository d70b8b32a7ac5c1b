//! Accounts and permissions: the route × caller matrix, credentials' life cycles, the
//! start-up refusal and the secrets scan, the class view and a roster imported over the
//! API.

pub(crate) mod class;
mod class_view;
pub(crate) mod credentials;
mod matrix;
mod personal;
mod roster;
mod visibility;
