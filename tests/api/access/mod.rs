//! Accounts and permissions: the route × caller matrix, credentials' life cycles, the
//! start-up refusal and the secrets scan.

mod class;
mod class_view;
mod credentials;
mod matrix;
mod visibility;
