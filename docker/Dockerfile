# ShakeLab lab server on the simulated plant. Kept trivially aligned with scripts/setup: the image
# runs the same setup script (the same apt packages), the same build script, and the same binary.
# There is no Docker engine on the development machines, so this file is not built in CI.
FROM debian:12
ENV DEBIAN_FRONTEND=noninteractive SHAKELAB_NO_BROWSER=1
WORKDIR /opt/shakelab
COPY . .
RUN apt-get update -qq && apt-get install -y -qq --no-install-recommends ca-certificates \
    && scripts/setup && scripts/build Release && rm -rf /var/lib/apt/lists/*
VOLUME ["/var/lib/shakelab"]
EXPOSE 8080
# Inside the container the server must listen on all interfaces; tokens protect it.
CMD ["build/server/shakelab", "serve", "--config", "config/shakelab.jsonc", \
     "--bind", "0.0.0.0", "--port", "8080", "--data-dir", "/var/lib/shakelab"]
