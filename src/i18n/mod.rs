//! The languages of problem details: English, as the code writes its messages, and
//! Brazilian Portuguese, from a catalogue of message templates (pure: no HTTP, no JSON).
//!
//! Messages are written in English where an error arises, in the core and the shell
//! alike. The catalogue pairs the English template of each message (its words, with named
//! placeholders for what varies) with its translation; a message is translated by
//! matching it against the English templates and filling the translation with the values
//! it binds. Nothing is assembled from translated fragments: a translation is a whole
//! sentence, which picks its own words where they depend on a value. The API chooses
//! the language of a request from its `Accept-Language` ([`Language::negotiate`]).

pub mod catalogue;
pub mod language;
pub mod lookup;
pub mod template;

pub use language::Language;
pub use lookup::translate;
