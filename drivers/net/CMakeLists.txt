# drivers/net — see drivers/README.md.
