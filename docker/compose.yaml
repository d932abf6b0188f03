# docker compose -f docker/compose.yaml up --build
services:
  shakelab:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    ports:
      - "127.0.0.1:8080:8080"
    volumes:
      - shakelab-data:/var/lib/shakelab
    restart: unless-stopped
volumes:
  shakelab-data:
