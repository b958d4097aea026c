#!/usr/bin/env bash
# Install flatloft as a systemd service, from the repository's root:
#   deploy/install.sh            build as you, then (through sudo) install, create the user
#                                and folders, enable and start
#   deploy/install.sh --no-build install the binary already in target/release
# Run it as yourself, not with sudo: cargo is on your PATH (not on sudo's secure_path), and a
# build as root would leave root-owned files in your target/. Only the install steps run as
# root. If you are root already, the build runs as $SUDO_USER when there is one.
# Uninstall: systemctl disable --now flatloft; remove the files listed below.
set -euo pipefail
cd "$(dirname "$0")/.."
build=1
[ "${1:-}" = "--no-build" ] && build=0

if [ "$build" = 1 ]; then
  if [ "$(id -u)" = 0 ]; then
    if [ -n "${SUDO_USER:-}" ] && [ "$SUDO_USER" != root ]; then
      # the build as the user who ran sudo, with their PATH and their target/
      sudo -u "$SUDO_USER" -H bash -lc 'cargo build --release --locked'
    else
      echo "install.sh: run me as the user who builds (I call sudo for the install), or build first and pass --no-build" >&2
      exit 2
    fi
  else
    cargo build --release --locked
  fi
fi
[ -x target/release/flatloft ] || { echo "install.sh: target/release/flatloft is missing: build it first" >&2; exit 2; }

# the rest as root
as_root() { if [ "$(id -u)" = 0 ]; then "$@"; else sudo "$@"; fi; }
as_root install -Dm755 target/release/flatloft            /usr/local/bin/flatloft
as_root install -Dm644 deploy/flatloft.service            /etc/systemd/system/flatloft.service
as_root install -Dm644 deploy/flatloft.sysusers           /usr/lib/sysusers.d/flatloft.conf
as_root install -Dm644 deploy/flatloft.tmpfiles           /usr/lib/tmpfiles.d/flatloft.conf
as_root install -Dm644 README.md                          /usr/local/share/doc/flatloft/README.md
# keep an edited config
[ -e /etc/flatloft/flatloft.toml ] || as_root install -Dm644 deploy/flatloft.toml /etc/flatloft/flatloft.toml
as_root install -d /etc/flatloft/profiles
as_root systemd-sysusers
as_root systemd-tmpfiles --create /usr/lib/tmpfiles.d/flatloft.conf
as_root systemctl daemon-reload
as_root systemctl enable --now flatloft
as_root systemctl --no-pager status flatloft || true
echo "Add the people who drop files and collect outputs to the group: sudo usermod -aG cutting NAME (then log in again)."
