# drivers/velodyne — see drivers/README.md.
