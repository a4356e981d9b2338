"""Where the live Foxglove server listens unless told otherwise: this machine only, Foxglove's usual port."""

DEFAULT_HOST = "127.0.0.1"  # loopback: --foxglove-host opens the server to other machines
DEFAULT_PORT = 8765  # Foxglove's usual WebSocket port
