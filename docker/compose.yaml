# nginx in front of two blendtile replicas that share one data volume, all built from Debian's
# packages (no image registry needed beyond a debian:bookworm base). From the repository's root:
#   docker-compose -f docker/compose.yaml up --build      (or `docker compose`)
# then http://localhost:8080/ (the playground) and the API as in the README.
# BLENDTILE_PUBLISH=127.0.0.1:18080 publishes elsewhere (scripts/docker-test.sh does).
x-blendtile: &blendtile
  image: blendtile:latest
  environment:
    BLENDTILE_CACHE_MB: "512"
    BLENDTILE_MAX_BODY_MB: "32"   # keep equal to client_max_body_size in nginx.conf
    BLENDTILE_LOG_FORMAT: json
  volumes:
    - blendtile-data:/data
  restart: unless-stopped

services:
  blendtile-1:
    <<: *blendtile
    build:
      context: ..
      dockerfile: docker/Dockerfile
  blendtile-2:
    <<: *blendtile
    depends_on:
      blendtile-1:
        condition: service_started   # built once, by blendtile-1
  nginx:
    image: blendtile-nginx:latest
    build:
      context: .
      dockerfile: nginx.Dockerfile
    ports:
      - "${BLENDTILE_PUBLISH:-8080}:8080"
    volumes:
      - ./nginx.conf:/etc/nginx/nginx.conf:ro
      - nginx-cache:/var/cache/nginx
    depends_on:
      blendtile-1:
        condition: service_healthy
      blendtile-2:
        condition: service_healthy
    restart: unless-stopped

volumes:
  blendtile-data:
  nginx-cache:
