# Boxwood beyond one machine (docs/DEPLOY.md): N `boxwood serve` replicas of
# one store behind an nginx front, and a batch render service.
#   docker compose -f docker/compose.yaml --profile init run --rm store   # the store, once
#   docker compose -f docker/compose.yaml up -d                           # replicas + front
#   docker compose -f docker/compose.yaml --profile batch run --rm render # an offline render
# The store and the editor's token live in the volume `scenes` (/data). The
# first replica is the primary: it alone has the token and writes edits,
# which it publishes by renaming an edited copy over the store; the others
# read the volume only and open the new file at their next request. Another
# replica is one more service like boxwood-2 and one more name in the
# front's command; the front's port is 8080 on the host.

x-replica: &replica
  image: localhost/boxwood:latest
  build:
    context: ..
    dockerfile: docker/Containerfile
    target: runtime
  volumes:
    - scenes:/data:ro
  restart: unless-stopped

services:
  boxwood-0:
    <<: *replica
    volumes:
      - scenes:/data
    command: [serve, --host, 0.0.0.0, --port, "8080", --replica, boxwood-0,
              --token-file, /data/editor.token, city=/data/city.db]
  boxwood-1:
    <<: *replica
    command: [serve, --host, 0.0.0.0, --port, "8080", --replica, boxwood-1, city=/data/city.db]
  boxwood-2:
    <<: *replica
    command: [serve, --host, 0.0.0.0, --port, "8080", --replica, boxwood-2, city=/data/city.db]

  front:
    image: localhost/boxwood-front:latest
    build:
      context: ..
      dockerfile: docker/Containerfile
      target: front
    command: [--listen, "80", --primary, "boxwood-0:8080",
              "boxwood-0:8080", "boxwood-1:8080", "boxwood-2:8080"]
    ports:
      - "8080:80"
    volumes:
      - front-cache:/var/cache/boxwood-front
    depends_on: [boxwood-0, boxwood-1, boxwood-2]
    restart: unless-stopped

  # Builds the store and the editor's token into the volume.
  store:
    <<: *replica
    profiles: [init]
    restart: "no"
    volumes:
      - scenes:/data
    entrypoint: [bash, -c]
    command:
      - boxwood build builtin:city -o /data/city.db &&
        head -c 24 /dev/urandom | od -An -tx1 | tr -d ' \n' >/data/editor.token

  # An offline render into the volume: any `boxwood render` or `merge` command
  # (shards: --tiles I/N, one run each, then `merge /data/renders/city.exr --shards N`).
  render:
    <<: *replica
    profiles: [batch]
    restart: "no"
    volumes:
      - scenes:/data
    healthcheck:
      disable: true
    command: [render, /data/city.db, -o, /data/city-8k.exr, --size, 8192x8192]

volumes:
  scenes:
  front-cache:
