# A server and a headless client rendering its stream to ./out (PNG files).
#   echo "some-long-random-token" > docker/token.txt && docker compose -f docker/compose.yaml up
services:
  server:
    build: { context: .., dockerfile: docker/Dockerfile.server }
    command: ["--token-file", "/run/secrets/fluidcast_token", "--scene", "dam_break"]
    secrets: [fluidcast_token]
    ports: ["7878:7878"]
  headless:
    build: { context: .., dockerfile: docker/Dockerfile.headless }
    depends_on: [server]
    command: ["--connect", "server:7878", "--token-file", "/run/secrets/fluidcast_token",
              "--frames", "120", "--every", "10", "--png-dir", "/out"]
    secrets: [fluidcast_token]
    volumes: ["../out/docker:/out"]
secrets:
  fluidcast_token:
    file: ./token.txt
