#!/bin/sh
# Runs a command inside a private network namespace with only loopback up and, where allowed,
# a private /dev/shm (a mount namespace with its own tmpfs), so that no DDS traffic of a test
# -- UDP or Fast DDS shared memory -- can reach or be reached by any other test, deployment or
# host. Falls back step by step: without mount namespaces the shared /dev/shm is used (the test
# still has its own DDS domain); without unshare at all the command runs directly (the default
# profile opens no socket anyway).
if unshare -n -m true 2>/dev/null; then
  exec unshare -n -m sh -c '
    mount --make-rprivate / 2>/dev/null
    mount -t tmpfs -o size=512m tmpfs /dev/shm 2>/dev/null ||
      echo "in_netns.sh: no private /dev/shm; sharing the host one" >&2
    ip link set lo up 2>/dev/null
    exec "$@"' sh "$@"
fi
if unshare -n true 2>/dev/null; then
  exec unshare -n sh -c 'ip link set lo up 2>/dev/null; exec "$@"' sh "$@"
fi
echo "in_netns.sh: unshare -n not permitted; running without a private network namespace" >&2
exec "$@"
