# A server and a headless client rendering its stream to ./out (PNG files), over TLS with a token:
#   echo "some-long-random-token" > docker/token.txt
#   scripts/make-test-cert docker/certs --host server     # throw-away CA; the certificate names "server"
#   docker compose -f docker/compose.yaml up
services:
  server:
    build: { context: .., dockerfile: docker/Dockerfile.server }
    command: ["--tls-cert", "/run/secrets/fluidcast_cert", "--tls-key", "/run/secrets/fluidcast_key",
              "--token-file", "/run/secrets/fluidcast_token", "--scene", "dam_break"]
    secrets: [fluidcast_token, fluidcast_cert, fluidcast_key]
    ports: ["7878:7878"]
  headless:
    build: { context: .., dockerfile: docker/Dockerfile.headless }
    depends_on: [server]
    command: ["--connect", "server:7878", "--tls-ca", "/run/secrets/fluidcast_ca",
              "--token-file", "/run/secrets/fluidcast_token",
              "--frames", "120", "--every", "10", "--png-dir", "/out"]
    secrets: [fluidcast_token, fluidcast_ca]
    volumes: ["../out/docker:/out"]
secrets:
  fluidcast_token:
    file: ./token.txt
  fluidcast_cert:
    file: ./certs/server.pem
  fluidcast_key:
    file: ./certs/server.key
  fluidcast_ca:
    file: ./certs/ca.pem
