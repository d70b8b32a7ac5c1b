//! Problem details in the request's language: the choice by `Accept-Language`, the
//! headers that say it, and every entry of the pt-BR catalogue translating a message the
//! server writes.

mod case;
mod catalogue;
mod class_cases;
mod connection_cases;
mod limits_cases;
mod negotiation;
mod personal_cases;
