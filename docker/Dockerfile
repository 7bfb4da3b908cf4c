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
# The image's own settings (listen on every interface, data in the volume, JSON logs); the
# environment still overrides any of them.
COPY docker/glidepath.toml /etc/glidepath/glidepath.toml
USER glidepath
WORKDIR /var/lib/glidepath
VOLUME /var/lib/glidepath
EXPOSE 8080
HEALTHCHECK --interval=10s --timeout=5s --start-period=10s --retries=3 \
    CMD ["glidepath", "client", "health", "--server", "http://127.0.0.1:8080"]
ENTRYPOINT ["glidepath"]
CMD ["serve", "--config", "/etc/glidepath/glidepath.toml"]
