# docker compose -f docker/compose.yaml up --build -d
# The engineer token of the first start is in the volume:
#   docker compose -f docker/compose.yaml exec shakelab cat /var/lib/shakelab/engineer.token
# (the first start's log names it too: docker compose -f docker/compose.yaml logs shakelab).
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
    # What realtime pacing (--pace realtime, plant.pace) needs inside a container: the loop
    # thread asks for SCHED_FIFO (sched_priority in the loop config) and locks its memory
    # (mlockall). Without these the server still runs, and says at start which it did not get.
    cap_add: [SYS_NICE, IPC_LOCK]
    ulimits:
      rtprio: 99
      memlock: -1
    # A container does not make a kernel real-time. 10 kHz deadlines hold on a PREEMPT_RT host
    # (Debian: linux-image-rt-amd64) with a core kept free of other work (isolcpus=3
    # nohz_full=3 on the kernel command line) that the container is pinned to:
    #   cpuset: "3"
    # /api/v1/table (loop.overruns, lateness percentiles) and /metrics show whether they hold.
    # On hardware, plant.kind "udp" talks to the I/O unit: give the container the host network
    # (network_mode: host) or a macvlan on the dedicated I/O Ethernet port.
    # Realtime pacing (plant.pace in the config is "fast", simulated time only):
    # command: [build/server/shakelab, serve, --config, config/shakelab.jsonc, --bind, 0.0.0.0,
    #           --port, "8080", --data-dir, /var/lib/shakelab, --pace, realtime]
volumes:
  shakelab-data:
