# Multi-stage build: compile in the Rust image, run from a slim Debian image as a
# non-root user. The binary embeds its migrations and pages, so nothing else is copied.
FROM rust:1.95-slim-bookworm AS build
WORKDIR /src
COPY Cargo.toml Cargo.lock ./
COPY src src
COPY migrations migrations
COPY static static
COPY benches benches
RUN cargo build --release --locked --bin quartercar

FROM debian:bookworm-slim
RUN useradd --system --uid 10001 --home-dir /data quartercar \
    && mkdir -p /data && chown quartercar /data
COPY --from=build /src/target/release/quartercar /usr/local/bin/quartercar
USER quartercar
ENV QUARTERCAR_BIND=0.0.0.0:8080 \
    QUARTERCAR_DATABASE=/data/quartercar.db
EXPOSE 8080
VOLUME ["/data"]
ENTRYPOINT ["quartercar"]
CMD ["serve"]
