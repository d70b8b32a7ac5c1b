mod analysis;
mod ingest;
mod oracle;
