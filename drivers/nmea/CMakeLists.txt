# drivers/nmea — see drivers/README.md.
