# Helpers shared by the scripts here (sourced, not run).

# A free TCP port on 127.0.0.1, from the kernel (bound, printed, released).
free_port() {
    python3 -c 'import socket
s = socket.socket()
s.bind(("127.0.0.1", 0))
print(s.getsockname()[1])
s.close()'
}
