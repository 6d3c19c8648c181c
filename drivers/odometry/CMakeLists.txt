# drivers/odometry — see drivers/README.md.
