"""Motion capture in: the msgpack datagram format, its validation, and the UDP receiver."""
