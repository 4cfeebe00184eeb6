# Helpers shared by the scripts here (sourced, not run).

# A free TCP port on 127.0.0.1, from the kernel (bound, printed, released).
free_port() {
    python3 -c 'import socket
s = socket.socket()
s.bind(("127.0.0.1", 0))
print(s.getsockname()[1])
s.close()'
}

# Installs Debian package $1 with apt-get; fails (status 1) when apt-get is missing.
apt_install() {
    if ! command -v apt-get >/dev/null 2>&1; then
        printf '%s: %s is missing and apt-get is not available\n' "${0##*/}" "$1" >&2
        return 1
    fi
    printf '%s: installing %s (apt-get)\n' "${0##*/}" "$1"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq "$1" >/dev/null
}
