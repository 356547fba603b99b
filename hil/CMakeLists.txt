# hil/ — filled in by the host-side work
