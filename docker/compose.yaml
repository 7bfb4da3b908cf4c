# glidepath + PostgreSQL.
#   export GLIDEPATH_ADMIN_TOKEN=gp_$(openssl rand -hex 32) GLIDEPATH_DB_PASSWORD=$(openssl rand -hex 24)
#   docker compose -f docker/compose.yaml up -d
# Both secrets come from the environment (or an .env file beside this one), never from this file.
# Scale the service with `--scale glidepath=3` behind a proxy: the servers share the database
# and each background job runs once.
services:
  db:
    image: postgres:15
    environment:
      POSTGRES_USER: glidepath
      POSTGRES_PASSWORD: ${GLIDEPATH_DB_PASSWORD:?set GLIDEPATH_DB_PASSWORD to the database password}
      POSTGRES_DB: glidepath
    volumes:
      - pgdata:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD-SHELL", "pg_isready -U glidepath -d glidepath"]
      interval: 5s
      timeout: 3s
      retries: 20
    restart: unless-stopped

  glidepath:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    depends_on:
      db:
        condition: service_healthy
    environment:
      GLIDEPATH_DATABASE_URL: postgres://glidepath:${GLIDEPATH_DB_PASSWORD:?set GLIDEPATH_DB_PASSWORD}@db:5432/glidepath
      GLIDEPATH_ADMIN_TOKEN: ${GLIDEPATH_ADMIN_TOKEN:?set GLIDEPATH_ADMIN_TOKEN to the first admin token}
    ports:
      - "8080:8080"
    volumes:
      - glidepath-data:/var/lib/glidepath
    # Ready: the service answers and reaches its database.
    healthcheck:
      test: ["CMD", "glidepath", "client", "health", "--server", "http://127.0.0.1:8080"]
      interval: 10s
      timeout: 5s
      start_period: 10s
      retries: 3
    restart: unless-stopped

volumes:
  pgdata:
  glidepath-data:
