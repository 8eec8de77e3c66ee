#!/usr/bin/env bash
# Installs what blendtile needs, from Debian's packages. Used by the README, .ci/run and
# docker/Dockerfile (both of its stages). Idempotent; needs root (or sudo).
#   scripts/install-deps.sh            build + test dependencies (CI, scripts/test.sh)
#   scripts/install-deps.sh --build    only what building needs (the container's build stage)
#   scripts/install-deps.sh --bench    also the tools the benchmarks compare against
#   scripts/install-deps.sh --fuzz     what building needs, and clang with its fuzzer runtime
#   scripts/install-deps.sh --runtime  only the shared libraries the built binaries load (the
#                                      container's runtime stage); tests/deploy checks the list
#   scripts/install-deps.sh --runtime-slim   the same without OpenImageIO (the slim image: PNG only)
#   scripts/install-deps.sh --docker   a container engine and what scripts/docker-test.sh uses
#   scripts/install-deps.sh MODE --print   print the package list and exit
set -euo pipefail

# curl is for the container's HEALTHCHECK. OpenImageIO is loaded only for JPEG, TIFF and EXR.
runtime_slim_packages=(
  libpng16-16 zlib1g libdeflate0 libcpp-httplib0.11 libspdlog1.10 libfmt9 libssl3 ca-certificates curl
)
runtime_packages=(libopenimageio2.4 "${runtime_slim_packages[@]}")
build_packages=(
  build-essential cmake ninja-build pkg-config git ca-certificates
  libopenimageio-dev libpng-dev zlib1g-dev libdeflate-dev libkissfft-dev nlohmann-json3-dev libcli11-dev
  libcpp-httplib-dev libspdlog-dev libssl-dev
)
test_packages=(
  openimageio-tools libgtest-dev libgmock-dev googletest libbenchmark-dev clang-format curl jq
  # Deployment tests: nginx in front of two replicas, promtool on /metrics, the playground in a
  # headless browser (playwright-core comes from npm, see tests/browser/package.json).
  nginx-light prometheus chromium nodejs npm
  # The soak test (bench/soak.sh, 60 s in CI) drives load with wrk.
  wrk
  # libFuzzer targets (fuzz/, scripts/fuzz.sh).
  clang libclang-rt-14-dev
)
bench_packages=(libvips-tools hyperfine libnoise-dev time)
fuzz_packages=(clang libclang-rt-14-dev)
# Debian's engine and compose; debootstrap makes the base images, as no registry is reachable.
docker_packages=(docker.io docker-compose debootstrap git curl jq ca-certificates python3)
case "${1:-}" in
  "") packages=("${build_packages[@]}" "${test_packages[@]}") ;;
  --build) packages=("${build_packages[@]}") ;;
  --bench) packages=("${build_packages[@]}" "${test_packages[@]}" "${bench_packages[@]}") ;;
  --fuzz) packages=("${build_packages[@]}" "${fuzz_packages[@]}") ;;
  --runtime) packages=("${runtime_packages[@]}") ;;
  --runtime-slim) packages=("${runtime_slim_packages[@]}") ;;
  --docker) packages=("${docker_packages[@]}") ;;
  *) echo "install-deps: unknown option $1" >&2; exit 2 ;;
esac
if [[ "${2:-}" == "--print" ]]; then
  printf '%s\n' "${packages[@]}"
  exit 0
fi

sudo=""
if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# A node from elsewhere (nodesource, nvm) is as good as Debian's.
if command -v node >/dev/null && command -v npm >/dev/null; then
  kept=()
  for p in "${missing[@]}"; do [[ $p == nodejs || $p == npm ]] || kept+=("$p"); done
  missing=("${kept[@]}")
fi
if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
