# The class server with its SQLite database on a named volume.
services:
  quartercar:
    build: .
    image: quartercar:latest
    environment:
      QUARTERCAR_BIND: "0.0.0.0:8080"
      QUARTERCAR_DATABASE: "/data/quartercar.db"
      # The host's name(s) students type, besides its IP address (see README).
      # QUARTERCAR_ALLOWED_HOSTS: "lab-server,lab-server.local"
      RUST_LOG: "info"
    ports:
      - "8080:8080"
    volumes:
      - quartercar-data:/data
    # SIGTERM stops the server within QUARTERCAR_DRAIN_SECONDS (30 s): running jobs
    # are queued again for the next start.
    stop_grace_period: 40s
    healthcheck:
      # The slim image has no curl; the binary's own request is enough.
      test: ["CMD", "quartercar", "health", "--url", "http://127.0.0.1:8080/healthz"]
      interval: 30s
      timeout: 5s
      retries: 3

volumes:
  quartercar-data:
