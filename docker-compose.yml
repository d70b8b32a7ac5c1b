# The class server with its SQLite database on a named volume (`docker compose up`).
#
# Profile `scale` (`docker compose --profile scale up --scale quartercar=0`): PostgreSQL
# on a named volume, health-checked, shared by two API processes (ports 8081 and 8082,
# no workers) and two worker processes (no HTTP). See README, "Several processes".
x-quartercar: &quartercar
  build: .
  image: quartercar:latest
  # SIGTERM stops a process within QUARTERCAR_DRAIN_SECONDS (30 s): running jobs are
  # queued again.
  stop_grace_period: 40s

x-shared-database: &shared-database
  QUARTERCAR_DATABASE: "postgres://quartercar:${QUARTERCAR_PG_PASSWORD:-change-me}@postgres/quartercar"
  RUST_LOG: "info"

x-api-health: &api-health
  # The slim image has no curl; the binary's own request is enough.
  test: ["CMD", "quartercar", "health", "--url", "http://127.0.0.1:8080/healthz"]
  interval: 30s
  timeout: 5s
  retries: 3

services:
  quartercar:
    <<: *quartercar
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
    healthcheck: *api-health

  postgres:
    profiles: ["scale"]
    image: postgres:15
    environment:
      POSTGRES_USER: quartercar
      POSTGRES_PASSWORD: "${QUARTERCAR_PG_PASSWORD:-change-me}"
      POSTGRES_DB: quartercar
    volumes:
      - quartercar-pg:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD", "pg_isready", "-U", "quartercar", "-d", "quartercar"]
      interval: 5s
      timeout: 5s
      retries: 12

  api-1: &api
    <<: *quartercar
    profiles: ["scale"]
    command: ["serve", "--workers", "0"]
    environment:
      <<: *shared-database
      QUARTERCAR_BIND: "0.0.0.0:8080"
      # QUARTERCAR_ALLOWED_HOSTS: "lab-server,lab-server.local"
    ports:
      - "8081:8080"
    depends_on:
      postgres:
        condition: service_healthy
    healthcheck: *api-health

  api-2:
    <<: *api
    ports:
      - "8082:8080"

  worker-1: &worker
    <<: *quartercar
    profiles: ["scale"]
    command: ["worker"]
    environment:
      <<: *shared-database
      # Jobs computed at once by this worker (default: the container's cores).
      # QUARTERCAR_CONCURRENCY: "4"
    depends_on:
      postgres:
        condition: service_healthy

  worker-2:
    <<: *worker

volumes:
  quartercar-data:
  quartercar-pg:
