#!/usr/bin/env bash
# docker/'s promises checked as text, in a second and with no engine (scripts/docker-test.sh
# builds and runs it all for real): both stages install with the script CI runs, the server runs
# as an unprivileged user with a health check and a data volume, the slim target has no
# OpenImageIO, compose shares one volume between two replicas behind an nginx built from Debian's
# package, and nginx's body limit is the server's default.
#   dockerfile_test.sh SOURCE_DIR
set -euo pipefail
src=$1
dockerfile="$src/docker/Dockerfile" compose="$src/docker/compose.yaml" nginx="$src/docker/nginx.conf"
# The Dockerfile with its continuation lines joined.
joined=$(mktemp)
trap 'rm -f "$joined"' EXIT
sed -e ':a' -e '/\\$/{N;s/\\\n//;ba' -e '}' "$dockerfile" >"$joined"
status=0
fail() { echo "FAIL: $*"; status=1; }
require() {  # FILE REGEX WHAT
  grep -Eq "$2" "$1" || fail "$(basename "$1"): $3"
}

grep -q 'scripts/install-deps.sh' "$src/.ci/run" || fail ".ci/run does not call scripts/install-deps.sh"
require "$dockerfile" '^FROM debian:bookworm AS build' "the build stage is not Debian bookworm"
require "$dockerfile" 'install-deps\.sh --build' "the build stage does not use install-deps.sh --build"
require "$dockerfile" '^FROM debian:bookworm-slim' "the runtime stage is not bookworm-slim"
require "$dockerfile" 'install-deps\.sh --runtime' "the runtime stage does not use install-deps.sh --runtime"
require "$dockerfile" 'scripts/build\.sh' "the build stage does not use scripts/build.sh"
user=$(sed -n 's/^USER \([^:]*\).*/\1/p' "$dockerfile" | tail -1)
[[ -n $user && $user != root && $user != 0 ]] || fail "the final stage runs as '${user:-root}'"
require "$joined" '^HEALTHCHECK .*CMD .*/healthz' "no HEALTHCHECK on /healthz"
require "$dockerfile" '^COPY --from=build /opt/blendtile/lib/blendtile/ /usr/local/lib/blendtile/' \
  "the runtime stage lacks the OpenImageIO codec module beside the binaries (../lib/blendtile/)"
require "$dockerfile" '^FROM debian:bookworm-slim AS slim' "no slim target"
slim=$(sed -n '/^FROM debian:bookworm-slim AS slim/,/^FROM /p' "$dockerfile")
grep -q 'install-deps\.sh --runtime-slim' <<<"$slim" || fail "the slim stage does not use --runtime-slim"
if grep -q 'lib/blendtile' <<<"$slim"; then fail "the slim stage copies the OpenImageIO module"; fi
if "$src/scripts/install-deps.sh" --runtime-slim --print | grep -qi openimageio; then
  fail "install-deps.sh --runtime-slim installs OpenImageIO"
fi
require "$dockerfile" '^VOLUME /data' "no /data volume"
require "$dockerfile" 'BLENDTILE_DATA_DIR=/data' "the data directory is not the volume"
require "$dockerfile" 'BLENDTILE_HOST=0\.0\.0\.0' "the server would listen on loopback only"

[[ $(grep -c 'blendtile-data:/data' "$compose") -ge 1 ]] || fail "compose: no shared data volume"
for replica in blendtile-1 blendtile-2; do
  grep -q "^  $replica:" "$compose" || fail "compose: no $replica"
  grep -q "server $replica:8080" "$nginx" || fail "nginx.conf: no upstream $replica"
done
grep -q 'nginx.conf:/etc/nginx/nginx.conf' "$compose" || fail "compose: nginx does not use docker/nginx.conf"
grep -q 'dockerfile: nginx.Dockerfile' "$compose" || fail "compose: nginx is not built from docker/nginx.Dockerfile"
grep -Eq '^  *image: *(nginx|[a-z.]+/)' "$compose" && fail "compose: an image pulled from a registry"
grep -Eq '^FROM debian:bookworm' "$src/docker/nginx.Dockerfile" || fail "nginx.Dockerfile: not on debian:bookworm"

server_mb=$(sed -n 's/^ *int max_body_mb = \([0-9]*\);.*/\1/p' "$src/server/include/blendtile/server/config.h")
nginx_mb=$(sed -n 's/^ *client_max_body_size \([0-9]*\)m;.*/\1/p' "$nginx")
[[ -n $server_mb && $server_mb == "$nginx_mb" ]] ||
  fail "nginx client_max_body_size ${nginx_mb:-?}m, the server's --max-body-mb default ${server_mb:-?}"
[[ $status == 0 ]] && echo "docker/: stages, user $user, health check, volume, compose and body limit as promised"
exit $status
