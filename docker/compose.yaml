# docker compose -f docker/compose.yaml up --build   (publishes on the host's loopback only)
services:
  wingbeat:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    ports:
      - "127.0.0.1:8080:8080"
    volumes:
      - wingbeat-data:/data
    environment:
      WINGBEAT_WORKERS: "2"
    stop_grace_period: 30s
volumes:
  wingbeat-data:
