# blendtile-server in a container. Build from the repository's root:
#   docker build -f docker/Dockerfile -t blendtile .                  # PNG, JPEG, TIFF, OpenEXR
#   docker build -f docker/Dockerfile --target slim -t blendtile:slim .   # PNG only, a fifth the size
#   docker run -p 8080:8080 -v blendtile-data:/data blendtile
# Both stages install their packages with the script CI uses (scripts/install-deps.sh);
# scripts/docker-test.sh builds and checks both images for real.

FROM debian:bookworm AS build
WORKDIR /src
COPY scripts/install-deps.sh scripts/
RUN scripts/install-deps.sh --build && rm -rf /var/lib/apt/lists/*
COPY . .
RUN rm -rf build \
 && scripts/build.sh build -DBLENDTILE_BUILD_TESTS=OFF -DBLENDTILE_BUILD_BENCH=OFF \
 && cmake --install build --prefix /opt/blendtile --strip

# PNG only: no OpenImageIO module and none of its libraries (OpenCV, FFmpeg, …). JPEG, TIFF and
# OpenEXR uploads and outputs get a 415 problem saying this build has no such codec.
FROM debian:bookworm-slim AS slim
COPY scripts/install-deps.sh /usr/local/share/blendtile/
RUN /usr/local/share/blendtile/install-deps.sh --runtime-slim && rm -rf /var/lib/apt/lists/*
COPY --from=build /opt/blendtile/bin/ /usr/local/bin/
# The data directory belongs to an unprivileged user; a new named volume takes its owner.
RUN useradd --system --uid 10001 --user-group --home-dir /data --no-create-home blendtile \
 && mkdir /data && chown blendtile:blendtile /data
USER blendtile:blendtile
ENV BLENDTILE_HOST=0.0.0.0 \
    BLENDTILE_PORT=8080 \
    BLENDTILE_DATA_DIR=/data \
    BLENDTILE_LOG_FORMAT=json
VOLUME /data
EXPOSE 8080
HEALTHCHECK --interval=10s --timeout=3s --start-period=5s --retries=3 \
  CMD curl -fsS -o /dev/null "http://127.0.0.1:${BLENDTILE_PORT}/healthz" || exit 1
# SIGTERM drains in-flight requests and exits 0 (docker stop).
STOPSIGNAL SIGTERM
ENTRYPOINT ["blendtile-server"]

# The default: the slim image with OpenImageIO and the codec module added.
FROM slim AS full
USER root
RUN /usr/local/share/blendtile/install-deps.sh --runtime && rm -rf /var/lib/apt/lists/*
# The OpenImageIO codec module, where the binaries look for it (../lib/blendtile/).
COPY --from=build /opt/blendtile/lib/blendtile/ /usr/local/lib/blendtile/
USER blendtile:blendtile
