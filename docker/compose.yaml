# glidepath + PostgreSQL.
#   GLIDEPATH_ADMIN_TOKEN=$(openssl rand -hex 32) docker compose -f docker/compose.yaml up -d
# Scale the service with `--scale glidepath=3` behind a proxy: the servers share the database
# and each background job runs once.
services:
  db:
    image: postgres:15
    environment:
      POSTGRES_USER: glidepath
      POSTGRES_PASSWORD: glidepath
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
      GLIDEPATH_DATABASE_URL: postgres://glidepath:glidepath@db:5432/glidepath
      GLIDEPATH_ADMIN_TOKEN: ${GLIDEPATH_ADMIN_TOKEN:?set GLIDEPATH_ADMIN_TOKEN to the first admin token}
    ports:
      - "8080:8080"
    volumes:
      - glidepath-data:/var/lib/glidepath
    restart: unless-stopped

volumes:
  pgdata:
  glidepath-data:
