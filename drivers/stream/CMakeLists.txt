# drivers/stream — see drivers/README.md.
