# glidepath: the supervision service in a small image.
#   docker build -f docker/Dockerfile -t glidepath .
# Every step here is also run by .ci/run (cargo build --release --locked) or by the tests
# (migrations against PostgreSQL, `glidepath serve` with no configuration file).

FROM rust:1.95-bookworm AS build
WORKDIR /src
COPY . .
RUN cargo build --release --locked --bin glidepath \
 && install -D target/release/glidepath /out/glidepath

FROM debian:bookworm-slim
RUN apt-get update \
 && apt-get install -y --no-install-recommends ca-certificates \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --uid 10001 --home-dir /var/lib/glidepath --create-home glidepath
COPY --from=build /out/glidepath /usr/local/bin/glidepath
COPY config/glidepath.example.toml /etc/glidepath/glidepath.toml
USER glidepath
WORKDIR /var/lib/glidepath
ENV GLIDEPATH_LISTEN=0.0.0.0:8080 \
    GLIDEPATH_DATABASE_URL=sqlite:/var/lib/glidepath/glidepath.db \
    GLIDEPATH_DATA_DIR=/var/lib/glidepath/data \
    GLIDEPATH_LOG_FORMAT=json
VOLUME /var/lib/glidepath
EXPOSE 8080
ENTRYPOINT ["glidepath"]
CMD ["serve", "--config", "/etc/glidepath/glidepath.toml"]
