//! Who may do what: the roles of a course, the scopes of an API token, the resolved caller
//! of a request ([`Actor`]), the rule that decides each use case ([`policy`]), and the
//! course roster a class starts from ([`roster`]).
//!
//! Nothing here does I/O: the API resolves a credential into an [`Actor`] through the
//! store, and the use cases ask [`policy`] before they read or change anything. Anything
//! the policy does not grant is denied.

mod actor;
pub mod policy;
mod role;
pub mod roster;
mod scope;

pub use actor::{Actor, Bench, Credential, Membership, Person};
pub use policy::{Denial, Sight};
pub use role::Role;
pub use scope::{Scope, Scopes};
