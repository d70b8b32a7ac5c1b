mod alloc;
mod analysis;
mod fuzz;
mod ingest;
mod oracle;
