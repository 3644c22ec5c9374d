# hal/: devices (camera, GPIO, UART, MAVLink, clock).
