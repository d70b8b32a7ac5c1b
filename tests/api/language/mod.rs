//! Problem details in the request's language: the choice by `Accept-Language`, the
//! headers that say it, every entry of the pt-BR catalogue translating a message the
//! server writes, and why a job did not succeed.

mod case;
mod catalogue;
mod class_cases;
mod connection_cases;
mod job_cases;
mod limits_cases;
mod negotiation;
mod personal_cases;
