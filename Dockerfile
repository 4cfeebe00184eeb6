# syntax=docker/dockerfile:1
#
# aosd: a multi-stage build. The builder compiles the release binary with the locked
# dependency set; the runtime image holds only that binary, on a slim base of the same
# Debian release (so its glibc matches), runs it as an unprivileged user, and checks its
# health with `aosd healthcheck` (so the image needs no curl). Needs BuildKit (the
# default builder since Docker 23) for the cache mounts.
#
#   docker build -t aosd:latest .
#   docker run --rm -p 8080:8080 aosd:latest

FROM rust:1.95-bookworm AS builder
WORKDIR /src

# The checkout's .cargo/config.toml tunes local builds for the building CPU; an image runs
# on other machines, so it is built for a portable x86-64 level instead (RUSTFLAGS takes
# precedence over that file). Raise it (x86-64-v3: AVX2, ~5 % faster) when every node has it.
ARG TARGET_CPU=x86-64-v2
ENV RUSTFLAGS="-C target-cpu=${TARGET_CPU}"

# The whole build context: Cargo.toml, Cargo.lock, src/, openapi/, benches/ (Cargo.toml
# names a [[bench]] target, so cargo will not parse the manifest without it) and any data
# the code embeds. .dockerignore keeps target/, .git/ and the ops files out.
COPY . .

# BuildKit cache mounts keep the crate downloads and the incremental target directory
# between builds; the binary is copied out of the (unpersisted) target mount.
RUN --mount=type=cache,target=/usr/local/cargo/registry \
    --mount=type=cache,target=/src/target \
    cargo build --release --locked \
    && install -D -m 0755 target/release/aosd /out/aosd

FROM debian:bookworm-slim AS runtime

# A fixed, unprivileged uid/gid so Kubernetes' runAsNonRoot can verify it numerically.
RUN groupadd --system --gid 10001 aosd \
    && useradd --system --uid 10001 --gid aosd --no-create-home --home-dir /nonexistent \
       --shell /usr/sbin/nologin aosd

COPY --from=builder /out/aosd /usr/local/bin/aosd

ENV AOSD_ADDR=0.0.0.0:8080 \
    AOSD_LOG_FORMAT=json

EXPOSE 8080

HEALTHCHECK --interval=15s --timeout=3s --start-period=5s --retries=3 \
    CMD ["/usr/local/bin/aosd", "healthcheck"]

USER 10001:10001

ENTRYPOINT ["/usr/local/bin/aosd"]
CMD ["serve"]
